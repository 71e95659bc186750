"""The kinematics REST service: translates JSON to and from the kinematics library."""
