//! The degrees of freedom a boundary condition fixes: six bits, translation x/y/z (bits 0-2)
//! and rotation x/y/z (bits 3-5), as in the .vxa `DofFixed`. One definition, used by the
//! morphology's checks, the topology and the voxel pass.

use std::ops::{BitOr, BitOrAssign};

/// A set of degrees of freedom (a bit mask with named constants, like a `bitflags` type).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(transparent)]
pub struct Dof(u8);

impl Dof {
    /// No degree of freedom.
    pub const NONE: Dof = Dof(0);
    /// Translation along x, y, z.
    pub const X: Dof = Dof(1);
    pub const Y: Dof = Dof(1 << 1);
    pub const Z: Dof = Dof(1 << 2);
    /// Rotation about x, y, z.
    pub const RX: Dof = Dof(1 << 3);
    pub const RY: Dof = Dof(1 << 4);
    pub const RZ: Dof = Dof(1 << 5);
    /// The three translations.
    pub const TRANSLATION: Dof = Dof(0b00_0111);
    /// The three rotations.
    pub const ROTATION: Dof = Dof(0b11_1000);
    /// All six: a voxel with every degree of freedom fixed does not move.
    pub const ALL: Dof = Dof(0b11_1111);

    /// The set of these bits, or `None` if a bit beyond the six degrees of freedom is set.
    pub const fn from_bits(bits: u8) -> Option<Dof> {
        if bits & !Dof::ALL.0 == 0 {
            Some(Dof(bits))
        } else {
            None
        }
    }

    /// The set of these bits, ignoring bits beyond the six degrees of freedom.
    pub const fn from_bits_truncate(bits: u8) -> Dof {
        Dof(bits & Dof::ALL.0)
    }

    /// The bit mask.
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// Translation along lattice axis `axis` (0 = x, 1 = y, 2 = z).
    #[inline(always)]
    pub const fn translation(axis: usize) -> Dof {
        Dof(Dof::X.0 << axis)
    }

    /// Rotation about lattice axis `axis` (0 = x, 1 = y, 2 = z).
    #[inline(always)]
    pub const fn rotation(axis: usize) -> Dof {
        Dof(Dof::RX.0 << axis)
    }

    /// True if every degree of freedom of `other` is in this set.
    #[inline(always)]
    pub const fn contains(self, other: Dof) -> bool {
        self.0 & other.0 == other.0
    }

    /// True if this set and `other` share a degree of freedom.
    #[inline(always)]
    pub const fn intersects(self, other: Dof) -> bool {
        self.0 & other.0 != 0
    }

    /// True if no degree of freedom is in the set.
    #[inline(always)]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// True if all six are in the set.
    #[inline(always)]
    pub const fn is_all(self) -> bool {
        self.0 == Dof::ALL.0
    }
}

impl BitOr for Dof {
    type Output = Dof;
    fn bitor(self, other: Dof) -> Dof {
        Dof(self.0 | other.0)
    }
}

impl BitOrAssign for Dof {
    fn bitor_assign(&mut self, other: Dof) {
        self.0 |= other.0;
    }
}

#[cfg(test)]
mod tests {
    use super::Dof;

    #[test]
    fn the_named_sets_are_the_vxa_bits() {
        // .vxa DofFixed: 63 fixes everything, bits 0-2 translation, 3-5 rotation.
        assert_eq!(Dof::ALL.bits(), 63);
        assert_eq!(Dof::TRANSLATION | Dof::ROTATION, Dof::ALL);
        assert_eq!(Dof::X | Dof::Y | Dof::Z, Dof::TRANSLATION);
        assert_eq!(Dof::RX | Dof::RY | Dof::RZ, Dof::ROTATION);
        for a in 0..3 {
            assert_eq!(Dof::translation(a).bits(), 1 << a);
            assert_eq!(Dof::rotation(a).bits(), 8 << a);
        }
    }

    #[test]
    fn bits_beyond_the_six_are_refused_or_dropped() {
        assert_eq!(Dof::from_bits(63), Some(Dof::ALL));
        assert_eq!(Dof::from_bits(0), Some(Dof::NONE));
        assert_eq!(Dof::from_bits(64), None);
        assert_eq!(Dof::from_bits_truncate(64 | 5), Dof::X | Dof::Z);
        assert_eq!(Dof::from_bits_truncate(255), Dof::ALL);
    }

    #[test]
    fn set_queries() {
        let xz = Dof::X | Dof::RZ;
        assert!(xz.contains(Dof::X) && !xz.contains(Dof::TRANSLATION));
        assert!(xz.intersects(Dof::TRANSLATION) && xz.intersects(Dof::ROTATION));
        assert!(!Dof::TRANSLATION.intersects(Dof::ROTATION));
        assert!(Dof::NONE.is_empty() && !xz.is_empty());
        assert!(Dof::ALL.is_all() && !xz.is_all());
        let mut d = Dof::NONE;
        d |= Dof::ROTATION;
        d |= Dof::TRANSLATION;
        assert!(d.is_all());
    }
}
