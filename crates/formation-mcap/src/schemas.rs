//! The schemas of `run.mcap`'s channels, stored in the file with them: Foxglove's
//! JSON Schemas (vendored unchanged under `schemas/`, see its README), two of
//! this project's own, and the ROS 2 `geometry_msgs/msg/Twist` definition.

/// A schema record: its name, its encoding and its text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schema {
    /// The type's name, such as `foxglove.FrameTransform`.
    pub name: &'static str,
    /// `jsonschema` or `ros2msg`.
    pub encoding: &'static str,
    /// The schema itself.
    pub data: &'static str,
}

/// A transform between two frames (Foxglove): `/tf`.
pub const FRAME_TRANSFORM: Schema = Schema {
    name: "foxglove.FrameTransform",
    encoding: "jsonschema",
    data: include_str!("../schemas/FrameTransform.json"),
};

/// Timestamped poses in one frame (Foxglove): `/formation/points`,
/// `/formation/estimates`.
pub const POSES_IN_FRAME: Schema = Schema {
    name: "foxglove.PosesInFrame",
    encoding: "jsonschema",
    data: include_str!("../schemas/PosesInFrame.json"),
};

/// One robot's `robot` (its frame's name), `v` (m/s) and `omega` (rad/s):
/// `/formation/commands`.
pub const COMMAND: Schema = Schema {
    name: "formation.Command",
    encoding: "jsonschema",
    data: include_str!("../schemas/formation.Command.json"),
};

/// The total formation error `E`: `/formation/error`.
pub const FORMATION_ERROR: Schema = Schema {
    name: "formation.FormationError",
    encoding: "jsonschema",
    data: include_str!("../schemas/formation.FormationError.json"),
};

/// The line of 80 `=` that precedes each dependency in a `ros2msg` schema.
pub const ROS2MSG_DELIMITER: &str =
    "================================================================================";

/// `geometry_msgs/msg/Twist` in the `ros2msg` encoding: its `.msg` definition,
/// then that of its field type `geometry_msgs/Vector3`, after the delimiter
/// line and `MSG: geometry_msgs/Vector3`: `/robot<N>/cmd_vel`.
pub const TWIST: Schema = Schema {
    name: "geometry_msgs/msg/Twist",
    encoding: "ros2msg",
    data: concat!(
        include_str!("../schemas/ros2/Twist.msg"),
        "\n",
        "================================================================================",
        "\nMSG: geometry_msgs/Vector3\n",
        include_str!("../schemas/ros2/Vector3.msg"),
    ),
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_twist_definition_is_twist_then_its_vector3() {
        let expected = "\
# This expresses velocity in free space broken into its linear and angular parts.

Vector3  linear
Vector3  angular

================================================================================
MSG: geometry_msgs/Vector3
# This represents a vector in free space.

# This is semantically different than a point.
# A vector is always anchored at the origin.
# When a trasform is applied to a vector only
# the rotational component is applied.

float64 x
float64 y
float64 z
";
        assert_eq!(TWIST.data, expected);
        assert_eq!(ROS2MSG_DELIMITER.len(), 80);
        assert!(ROS2MSG_DELIMITER.bytes().all(|b| b == b'='));
        assert_eq!(
            TWIST
                .data
                .lines()
                .filter(|l| *l == ROS2MSG_DELIMITER)
                .count(),
            1
        );
        // The field lines a parser sees, comments and blank lines left out.
        let fields: Vec<&str> = TWIST
            .data
            .lines()
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .collect();
        assert_eq!(
            fields,
            [
                "Vector3  linear",
                "Vector3  angular",
                ROS2MSG_DELIMITER,
                "MSG: geometry_msgs/Vector3",
                "float64 x",
                "float64 y",
                "float64 z"
            ]
        );
    }

    #[test]
    fn the_json_schemas_parse_and_carry_their_names_as_titles() {
        for schema in [FRAME_TRANSFORM, POSES_IN_FRAME, COMMAND, FORMATION_ERROR] {
            let value: serde_json::Value = serde_json::from_str(schema.data).unwrap();
            assert_eq!(value["title"], schema.name);
            assert_eq!(schema.encoding, "jsonschema");
        }
    }
}
