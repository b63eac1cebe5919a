# The vehicle (ALICE, a modified SPARUS II; paper §2.2, Fig. 6): where its docking
# sensors sit, declared once. Every component that needs a mount loads this file
# (the sonar driver and detector, fusion, and the simulator's camera, which renders
# from the same place), so the vehicle and the simulator can never disagree.
# Body frame FRD: x forward, y right, z down, origin at the vehicle's reference point.
/**:
  ros__parameters:
    # Teledyne BlueView M900 in the nose, tilted 5 deg down.
    sonar_mount: {xyz: [0.9, 0.0, 0.05], tilt_deg: 5.0}
    # Allied Vision Manta G-917 just behind and above it, looking straight ahead.
    camera_mount: {xyz: [0.95, 0.0, 0.10], tilt_deg: 0.0}
