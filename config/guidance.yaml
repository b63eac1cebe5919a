# Docking sequence settings of the vehicle (paper §4). Only the deployment's choices are
# here; the rest keep their declared defaults (`dockline component list -v`,
# components/guidance/README.md).
guidance:
  ros__parameters:
    approach_depth: 3.0       # [m] GOTO / FLS_DETECT depth (paper §5.1: 3 m)
    close_speed: 0.1          # [m/s] HANDSHAKE onwards (paper §6)
    max_retries: 3
    max_depth: 8.0            # [m] abort deeper than this
    min_altitude: 1.0         # [m] abort closer to the seabed
    safe_standoff: 10.0       # [m] abort position from the dock
    safe_depth: 1.5           # [m]
