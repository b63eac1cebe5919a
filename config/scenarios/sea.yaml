# Paper §5.3: preliminary sea trial in Haifa Bay. Docking component at 4.5 m,
# vehicle at 3 m, extremely noisy sonar, daylight (LEDs hard to see), a swell.
name: sea (paper 5.3, noisy sonar, daylight)
seed: 3
duration: 400
vehicle:
  start: {north: -40.0, east: 5.0, depth: 3.0, yaw_deg: -5.0}
dock: {north: 0.0, east: 0.0, yaw_deg: 20.0, component_depth: 4.5, cable_length: 10.0}
current: {north: 0.15, east: -0.10, turbulence: 0.05}
waves: {hs: 0.8, tp: 6.0, direction_deg: 200.0}
water: {attenuation: 0.35, backscatter: 0.15, seabed_depth: 25.0, sound_speed: 1530.0}
light: {ambient: 1.0, sun_glints: 20}
sonar: {noise: 3.0, stripes: 10, spikes_per_ping: 60, dvl_interference: 0.2}
distractors:
  vessel: {enabled: true, position: [8.0, 25.0], length: 14.0, beam: 4.5, draft: 1.8}
  floaters: [15.0, -10.0, -5.0, 30.0]
