# Generated from idl/dockline_msgs/sensors.idl by idl/gen_ros2_package.py: do not edit; change the IDL.

# Pressure sensor sample: the vehicle's depth sensor (Keller PA-9LD) on nav/pressure and the docking component's (Bar02) on dock/pressure, the feedback of heave compensation.

dockline_msgs/Header header  # [-] stamp: time of the measurement; frame_id: sensor frame
float64 pressure  # [Pa] absolute pressure
float64 temperature  # [degC] water temperature at the sensor
float64 depth  # [m] depth of the sensor below the surface, positive down
float64 pressure_variance  # [Pa^2] variance of pressure
float64 depth_variance  # [m^2] variance of depth
float64 surface_pressure  # [Pa] atmospheric pressure used for the depth conversion
float64 water_density  # [kg/m^3] density used for the depth conversion
