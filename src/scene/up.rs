//! A model's up axis, and the quarter or half turn that makes it +y.

/// Which of a model's axes points up. illum's world is y-up with the front toward +z (as in
/// glTF); a model saved z-up (most scans and CAD exports) is turned so that its +z points up
/// and its −y faces the camera.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Up {
    #[serde(rename = "x", alias = "+x")]
    X,
    #[serde(rename = "-x")]
    NegX,
    #[default]
    #[serde(rename = "y", alias = "+y")]
    Y,
    #[serde(rename = "-y")]
    NegY,
    #[serde(rename = "z", alias = "+z")]
    Z,
    #[serde(rename = "-z")]
    NegZ,
}

impl Up {
    /// `x`, `+x`, `-x`, … as the command line and scene files write it.
    pub fn parse(text: &str) -> Result<Up, String> {
        match text.trim() {
            "x" | "+x" => Ok(Up::X),
            "-x" => Ok(Up::NegX),
            "y" | "+y" => Ok(Up::Y),
            "-y" => Ok(Up::NegY),
            "z" | "+z" => Ok(Up::Z),
            "-z" => Ok(Up::NegZ),
            other => Err(format!("{other:?} is not an axis: x, -x, y, -y, z or -z")),
        }
    }

    pub const ALL: [Up; 6] = [Up::Y, Up::Z, Up::NegZ, Up::X, Up::NegX, Up::NegY];

    /// The axis as the command line and scene files write it.
    pub fn name(self) -> &'static str {
        match self {
            Up::X => "x",
            Up::NegX => "-x",
            Up::Y => "y",
            Up::NegY => "-y",
            Up::Z => "z",
            Up::NegZ => "-z",
        }
    }

    /// [`turn`](Self::turn) as a rotation (for a node's transform rather than its vertices).
    pub fn rotation(self) -> glam::DQuat {
        let axis = |v: [f32; 3]| glam::DVec3::from_array(self.turn(v).map(f64::from));
        glam::DQuat::from_mat3(&glam::DMat3::from_cols(
            axis([1.0, 0.0, 0.0]),
            axis([0.0, 1.0, 0.0]),
            axis([0.0, 0.0, 1.0]),
        ))
    }

    /// `v` turned so this axis becomes +y (a quarter or half turn; lengths and handedness kept).
    pub fn turn(self, [x, y, z]: [f32; 3]) -> [f32; 3] {
        match self {
            Up::Y => [x, y, z],
            Up::NegY => [x, -y, -z],
            Up::X => [-y, x, z],
            Up::NegX => [y, -x, z],
            Up::Z => [x, z, -y],
            Up::NegZ => [x, -z, y],
        }
    }
}
