# Paper §5.3: preliminary sea trial in Haifa Bay. Docking component at 4.5 m, vehicle at
# 3 m (Table 3 rows 2-3), extremely noisy sonar, daylight (LEDs hard to see), a swell.
# Calibrated to Table 3 with `dockline eval table3` (README "Table 3"); each calibrated
# constant names the row it comes from. The vehicle starts 55 m out, beyond the sonar's
# reach here, so the FLS figure is the world's and not the start's.
name: sea (paper 5.3, calibrated to Table 3)
seed: 3
duration: 400
vehicle:
  start: {north: -55.0, east: 5.0, depth: 3.0, yaw_deg: -5.0}
dock:
  north: 0.0
  east: 0.0
  yaw_deg: 20.0
  component_depth: 4.5
  cable_length: 10.0
  led_power: 4.5          # [-] Table 3 sea light rows: 3.0 m at 196 x 136 px (paper 4), 6.0 m at full size (paper 5.5)
current: {north: 0.15, east: -0.10, turbulence: 0.05}
waves: {hs: 0.8, tp: 6.0, direction_deg: 200.0}
water:
  attenuation: 0.35       # [1/m] coastal water (not fitted)
  backscatter: 0.15
  halo: 0.1               # [-] Table 3 light and ArUco rows: a stronger halo washes out the markers and lights the pool end to end
  forward_scatter: 0.003  # [rad] Table 3 sea ArUco row: 3.0 m (paper 2.5); 0.005 ends ArUco entirely
  seabed_depth: 25.0
  sound_speed: 1530.0
light: {ambient: 1.0, sun_glints: 20}
sonar:
  noise: 3.0
  stripes: 10
  spikes_per_ping: 60
  dvl_interference: 0.2
  echo_loss_db_per_m: 0.3      # [dB/m] Table 3 sea FLS row: 22.5 m on seeds 1 and 3 (paper 25); 0.1 reaches the start, 0.5 gives 15 m
  noise_growth_db_per_m: 0.15
distractors:
  vessel: {enabled: true, position: [8.0, 25.0], length: 14.0, beam: 4.5, draft: 1.8}
  floaters: [15.0, -10.0, -5.0, 30.0]
