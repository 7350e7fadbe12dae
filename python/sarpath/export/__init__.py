"""What leaves sarpath for the tools drone people already use: a scene as
a Gazebo world (`sdf`), a recorded flight as a ROS 2 bag (`ros2`), a
flight as a mission (`mission`) in a QGroundControl `.plan` (`qgc`) or `QGC WPL 110` (`wpl`). Each
export reads a scene or a finished flight (its `FlightResult` and
`FlightRecord`), never the loop's internals."""
