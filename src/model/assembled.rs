//! A LaneProgram with the names and descriptions the assembly gave its parts.

use super::guards::GuardInfo;
use super::parts::{BearingRating, ChannelInfo, Housing, LddInfo, MeshGearing};
use super::stages::MeshLaw;
use crate::excitation::ripple::RippleOrders;
use crate::program::LaneProgram;

/// A LaneProgram with the names the assembly gave its parts.
#[derive(Debug, Clone)]
pub struct Assembled {
    pub program: LaneProgram,
    pub dof_names: Vec<String>,
    pub spring_names: Vec<String>,
    pub mesh_names: Vec<String>,
    pub channels: Vec<ChannelInfo>,
    pub ldds: Vec<LddInfo>,
    /// Generator speed over rotor speed for a rigid rotation.
    pub gear_ratio: f64,
    /// Meshes of stages with a face width, for the ISO 6336 ratings.
    pub gearings: Vec<MeshGearing>,
    pub bearings: Vec<BearingRating>,
    /// Housings of bending-torsional stages with a housing mass.
    pub housings: Vec<Housing>,
    /// What each of the program's guards bounds.
    pub guards: Vec<GuardInfo>,
    /// The designs' ripple orders, derived once: the kernel's, each design's, the excited ones.
    pub ripple: RippleOrders,
    /// Each stage's kinds of mesh with their stiffness and where it came from.
    pub mesh_laws: Vec<MeshLaw>,
}

impl Assembled {
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }
}
