//! The LaneProgram: the one contract between the drivetrain model and the backends.
//!
//! Everything here is plain `#[repr(C)]` data (bytemuck `Pod`), written by `model/` and read by
//! `solve/`. A backend that runs in single precision casts these f64 values once when it loads a
//! program; the layout and the meaning of every field stay the same, so both backends interpret
//! the same program. This module depends on nothing else in the crate.
//!
//! Coordinates: DOF 0 is the reference (the rotor). Every other rotation is stored as a deviation
//! `psi_i = theta_i - ratio_i * theta_ref`, so that deflections never subtract two large angles.
//! The reference advances as a speed; its angle is never needed.

mod elements;
pub mod lane;
pub mod laws;
pub mod real;
pub mod state;
pub mod step;
pub mod trig;

pub use elements::*;

#[cfg(test)]
mod tests {
    use super::*;

    /// The structs must have no implicit padding: a GPU reads them field by field at the offsets
    /// given here, so a silent change of size is a silent change of meaning.
    #[test]
    fn struct_sizes_are_padding_free() {
        assert_eq!(std::mem::size_of::<Dof>(), 16);
        assert_eq!(std::mem::size_of::<Spring>(), 24 + 8 * 8);
        assert_eq!(std::mem::size_of::<Thrust>(), 16 + 3 * 8);
        assert_eq!(std::mem::size_of::<Gyroscopic>(), 32 + 13 * 8);
        assert_eq!(std::mem::size_of::<Follow>(), 16 + 3 * 8);
        assert_eq!(std::mem::size_of::<Mooring>(), 8 + 19 * 8);
        assert_eq!(
            std::mem::size_of::<Mesh>(),
            10 * 4 + 8 * 8 + 8 + 6 * 8 + 16 + 4 * 8 + 2 * 8 * 8 + 6 * 8
        );
        assert_eq!(std::mem::size_of::<PhaseGroup>(), 8 + 3 * 8);
        assert_eq!(std::mem::size_of::<Channel>(), 16);
        assert_eq!(std::mem::size_of::<Ldd>(), 16 + 4 * 8);
        assert_eq!(std::mem::size_of::<Unbalance>(), 4 * 4 + 8);
        assert_eq!(std::mem::size_of::<BearingLoad>(), 4 * 4 + 5 * 8);
        assert_eq!(std::mem::size_of::<BallBearing>(), 4 * 4 + 2 * 8);
        assert_eq!(std::mem::size_of::<TorqueLimiter>(), 2 * 4 + 2 * 8);
        assert_eq!(std::mem::size_of::<Guard>(), 2 * 4 + 2 * 8);
        assert_eq!(std::mem::size_of::<Header>(), 22 * 4 + 9 * 8);
    }
}
