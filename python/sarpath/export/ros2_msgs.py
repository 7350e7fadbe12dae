"""The ROS 2 message definitions the bag's schemas carry (`ros2msg`, as
rosbag2 writes them into an MCAP): each type's `.msg` text followed by the
text of every type it uses, so a reader without the ROS packages installed
(Foxglove, `rosbags`, `mcap-ros2-support`) can decode the messages.

The texts are the public interface definitions of ROS 2 Humble / Jazzy
(`std_msgs`, `geometry_msgs`, `nav_msgs`, `sensor_msgs`, `tf2_msgs`,
`rosgraph_msgs`, `octomap_msgs`), with their comments left out; nested
types are spelled with their package, which both the `.msg` grammar and
the readers accept.
"""

from __future__ import annotations

_SEPARATOR = "=" * 80

#: each type's own fields, and the types they use
_DEFINITIONS: dict[str, tuple[str, tuple[str, ...]]] = {
    "builtin_interfaces/Time": ("int32 sec\nuint32 nanosec\n", ()),
    "std_msgs/Header": ("builtin_interfaces/Time stamp\nstring frame_id\n", ("builtin_interfaces/Time",)),
    "rosgraph_msgs/Clock": ("builtin_interfaces/Time clock\n", ("builtin_interfaces/Time",)),
    "geometry_msgs/Vector3": ("float64 x\nfloat64 y\nfloat64 z\n", ()),
    "geometry_msgs/Point": ("float64 x\nfloat64 y\nfloat64 z\n", ()),
    "geometry_msgs/Quaternion": ("float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", ()),
    "geometry_msgs/Pose": ("geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
                           ("geometry_msgs/Point", "geometry_msgs/Quaternion")),
    "geometry_msgs/PoseStamped": ("std_msgs/Header header\ngeometry_msgs/Pose pose\n",
                                  ("std_msgs/Header", "geometry_msgs/Pose")),
    "geometry_msgs/PoseWithCovariance": ("geometry_msgs/Pose pose\nfloat64[36] covariance\n",
                                         ("geometry_msgs/Pose",)),
    "geometry_msgs/Twist": ("geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
                            ("geometry_msgs/Vector3",)),
    "geometry_msgs/TwistWithCovariance": ("geometry_msgs/Twist twist\nfloat64[36] covariance\n",
                                          ("geometry_msgs/Twist",)),
    "geometry_msgs/Transform": ("geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
                                ("geometry_msgs/Vector3", "geometry_msgs/Quaternion")),
    "geometry_msgs/TransformStamped": (
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
        ("std_msgs/Header", "geometry_msgs/Transform")),
    "tf2_msgs/TFMessage": ("geometry_msgs/TransformStamped[] transforms\n", ("geometry_msgs/TransformStamped",)),
    "nav_msgs/Odometry": (
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        ("std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/TwistWithCovariance")),
    "nav_msgs/Path": ("std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
                      ("std_msgs/Header", "geometry_msgs/PoseStamped")),
    "sensor_msgs/PointField": (
        "uint8 INT8 = 1\nuint8 UINT8 = 2\nuint8 INT16 = 3\nuint8 UINT16 = 4\nuint8 INT32 = 5\nuint8 UINT32 = 6\n"
        "uint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n", ()),
    "sensor_msgs/PointCloud2": (
        "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\nbool is_bigendian\n"
        "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
        ("std_msgs/Header", "sensor_msgs/PointField")),
    "octomap_msgs/Octomap": ("std_msgs/Header header\nbool binary\nstring id\nfloat64 resolution\nint8[] data\n",
                             ("std_msgs/Header",)),
}


def _uses(name: str) -> list[str]:
    """Every type `name` uses, at any depth, each once, nearest first."""
    order: list[str] = []
    todo = list(_DEFINITIONS[name][1])
    while todo:
        dep = todo.pop(0)
        if dep not in order:
            order.append(dep)
            todo.extend(_DEFINITIONS[dep][1])
    return order


def msgdef(name: str) -> str:
    """The schema text of type `name` (`package/msg/Type`, as rosbag2 names
    a schema), its dependencies appended after separator lines as rosbag2
    writes them (named `package/Type`)."""
    name = name.replace("/msg/", "/")
    parts = [_DEFINITIONS[name][0]]
    parts += [f"{_SEPARATOR}\nMSG: {dep}\n{_DEFINITIONS[dep][0]}" for dep in _uses(name)]
    return "".join(parts)
