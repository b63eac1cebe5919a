# placeholder until the camera driver lands
