# Generated from idl/dockline_msgs/sensors.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# One FLS ping as a polar image (beams x range bins), in the spirit of marine_acoustic_msgs/ProjectedSonarImage. FLS frame as in eq. (1): x forward, y right, z down; azimuth theta_s positive towards +y. Topic: sonar/image.

# Element type of SonarImage_.data; multi-byte elements are little-endian.
uint8 DTYPE_UINT8=0
uint8 DTYPE_UINT16=1
uint8 DTYPE_UINT32=2
uint8 DTYPE_FLOAT32=3
# Where a ping came from.
uint8 SOURCE_LIVE=0
uint8 SOURCE_REPLAY=1
uint8 SOURCE_SIM=2

dockline_msgs/Header header  # [-] stamp: time of the ping; frame_id: FLS frame
uint64 ping_number  # [-] ping counter of the sonar, increases by one per ping
uint8 source  # [-] SonarImage__SOURCE_*
uint32 n_beams  # [-] number of beams (image columns)
uint32 n_bins  # [-] number of range bins (image rows)
float32[] beam_azimuths  # [rad] azimuth theta_s of each beam centre, n_beams elements, beam-index order
float32[] ranges  # [m] range r of each bin centre, n_bins elements, increasing
uint8 dtype  # [-] element type of data, SonarImage__DTYPE_*
byte[] data  # [-] echo intensities, element (bin, beam) at index bin*n_beams+beam (beam fastest)
float64 horizontal_beamwidth  # [rad] -3 dB width of one beam in azimuth
float64 vertical_beamwidth  # [rad] -3 dB width of the beams in elevation (20 deg on the M900, §3.1)
float64 horizontal_fov  # [rad] total azimuth field of view (2 theta_s_max, eq. 16)
float64 vertical_fov  # [rad] total elevation field of view
float64 range_resolution  # [m] bin spacing, alpha of eq. (2)
float64 min_range  # [m] start of the configured range window
float64 max_range  # [m] end of the configured range window (the sonar's max-range setting)
float64 frequency  # [Hz] acoustic centre frequency
float64 sound_speed  # [m/s] speed of sound used to convert time of flight to range
float64 gain  # [dB] receiver gain applied by the sonar
float64 ping_rate  # [Hz] configured ping rate
