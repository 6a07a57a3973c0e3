//! What the assembly says of a program's parts: channel, LDD, gear, bearing and housing
//! descriptions that the rows, the ratings and the report read.

/// What a channel is called and in which unit it is written.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    pub name: String,
    pub unit: String,
}

/// What an LDD describes.
#[derive(Debug, Clone, PartialEq)]
pub struct LddInfo {
    pub component: String,
    pub quantity: String,
    pub unit: String,
    /// The shaft whose revolutions are counted (relative to its carrier for planets).
    pub shaft: String,
}

/// One gear of a mesh, as the ISO 6336 rating sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct GearInMesh {
    /// The gear's component name (`stage1_sun`, `stage1_planet2`, `hss_pinion`, ...).
    pub name: String,
    pub teeth: u32,
    /// Its revolutions relative to its carrier per revolution the mesh's LDD counts.
    pub revolutions_per_ldd_revolution: f64,
    pub base_radius_m: f64,
}

/// What the gear rating needs of one mesh: its LDD and both gears' geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshGearing {
    pub mesh: String,
    pub ldd: usize,
    /// The pinion (the smaller gear of an external mesh, the planet of an internal one), then
    /// the wheel.
    pub gears: [GearInMesh; 2],
    pub normal_module_m: f64,
    pub pressure_angle_deg: f64,
    pub helix_angle_deg: f64,
    pub face_width_m: f64,
    /// A ring gear mesh: the flank curvatures subtract, (u - 1)/u in the contact stress.
    pub internal: bool,
}

/// A bearing whose equivalent dynamic load is a channel (static reactions of its shaft to its
/// stage's mesh force) with an LDD over its shaft's revolutions.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingRating {
    pub name: String,
    pub channel: usize,
    pub ldd: usize,
    pub dynamic_rating_n: f64,
    pub life_exponent: f64,
    /// P over the mesh force: the static reaction and the X, Y of P = X F_r + Y F_a.
    pub load_per_mesh_force: f64,
}

/// A stage's housing as a rigid mass on which its bearings' support forces act.
#[derive(Debug, Clone, PartialEq)]
pub struct Housing {
    pub stage: String,
    pub mass_kg: f64,
    /// Per axis (x, y, z): the support-force channels whose sum acts on the housing.
    pub axes: Vec<(&'static str, Vec<usize>)>,
}
