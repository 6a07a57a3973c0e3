//! The failure modes a component is rated in: what a damage row, a lifetime row and the verdict
//! say a number is of. The names are the tables' `mode` column.

use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FailureMode {
    /// Tooth-root bending, ISO 6336-3.
    GearRoot,
    /// Flank pitting, ISO 6336-2.
    GearFlank,
    /// Rolling-contact fatigue, ISO 281.
    Bearing,
    /// A shaft's short-term damage-equivalent load: no S-N curve, so no damage.
    ShaftDel,
}

impl FailureMode {
    pub const ALL: [FailureMode; 4] = [
        FailureMode::GearRoot,
        FailureMode::GearFlank,
        FailureMode::Bearing,
        FailureMode::ShaftDel,
    ];

    /// The name the tables write.
    pub fn name(self) -> &'static str {
        match self {
            FailureMode::GearRoot => "gear_root",
            FailureMode::GearFlank => "gear_flank",
            FailureMode::Bearing => "bearing",
            FailureMode::ShaftDel => "shaft_del",
        }
    }

    /// The mode a table's `mode` value names.
    pub fn parse(name: &str) -> Option<FailureMode> {
        FailureMode::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Rated against an ISO 6336 S-N curve, whose validated range a damage may leave.
    pub fn is_gear(self) -> bool {
        matches!(self, FailureMode::GearRoot | FailureMode::GearFlank)
    }

    /// A DEL, which has no damage: its lifetime sums cycles, not Miner's damage.
    pub fn is_shaft(self) -> bool {
        self == FailureMode::ShaftDel
    }
}

/// Ordered by name, as the tables' rows always were.
impl Ord for FailureMode {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.name().cmp(other.name())
    }
}

impl PartialOrd for FailureMode {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for FailureMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A mode equals its table name, so that a row can be picked by the name a reader gives.
impl PartialEq<str> for FailureMode {
    fn eq(&self, other: &str) -> bool {
        self.name() == other
    }
}

impl PartialEq<&str> for FailureMode {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

impl serde::Serialize for FailureMode {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}
