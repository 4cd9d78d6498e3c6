//! Orthographic cameras for the three views, and the faces of voxel cubes in view space.

use plotters::style::RGBColor;

/// A point or direction in lattice space, in voxel lengths (x along the beam, z up).
pub type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: V3) -> V3 {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Which way the actuator is looked at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// From the front (−y), above and the free end's side: three faces of the beam.
    Iso,
    /// From the front (−y): x to the right, z up; shows bending.
    Side,
    /// From above (+z): x to the right, y up.
    Top,
}

impl View {
    /// The view's name on the command line (`iso`, `side`, `top`).
    pub fn name(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::Side => "side",
            View::Top => "top",
        }
    }
}

impl std::str::FromStr for View {
    type Err = String;

    /// `iso`, `side` or `top`; the error lists them.
    fn from_str(s: &str) -> Result<View, String> {
        match s {
            "iso" => Ok(View::Iso),
            "side" => Ok(View::Side),
            "top" => Ok(View::Top),
            other => Err(format!(
                "unknown view {other:?}; the views are: iso, side, top"
            )),
        }
    }
}

/// An orthographic camera: screen axes and the direction towards the viewer.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    right: V3,
    up: V3,
    toward_viewer: V3,
    light: V3,
}

impl Camera {
    /// The camera of a view.
    pub fn new(view: View) -> Camera {
        let (toward_viewer, right, up) = match view {
            View::Side => ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            View::Top => ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            View::Iso => {
                let v = normalize([0.45, -1.0, 0.8]);
                let r = normalize(cross([0.0, 0.0, 1.0], v));
                (v, r, cross(v, r))
            }
        };
        Camera {
            right,
            up,
            toward_viewer,
            light: normalize([-0.35, -0.6, 1.0]),
        }
    }

    /// Screen coordinates (right, up) of a point, in voxel lengths.
    pub fn project(&self, p: V3) -> (f64, f64) {
        (dot(p, self.right), dot(p, self.up))
    }

    /// Distance towards the viewer (larger is nearer).
    pub fn depth(&self, p: V3) -> f64 {
        dot(p, self.toward_viewer)
    }

    /// True if a face with outward normal `n` faces the viewer.
    pub fn sees(&self, n: V3) -> bool {
        dot(n, self.toward_viewer) > 1e-9
    }

    /// Lambert shading factor of a face with outward normal `n` (ambient 0.55).
    pub fn brightness(&self, n: V3) -> f64 {
        0.55 + 0.45 * dot(n, self.light).max(0.0)
    }
}

/// One face of a voxel cube in screen space.
#[derive(Clone, Debug, PartialEq)]
pub struct Face {
    /// The four corners, in screen voxel lengths, in order around the face.
    pub corners: [(f64, f64); 4],
    /// Depth of the face's centre (larger is nearer).
    pub depth: f64,
    /// Fill colour, already shaded.
    pub colour: RGBColor,
}

/// The outward unit normal of face `f` (0..6: −x, +x, −y, +y, −z, +z).
pub fn normal(f: usize) -> V3 {
    let mut n = [0.0; 3];
    n[f / 2] = if f & 1 == 0 { -1.0 } else { 1.0 };
    n
}

/// The lattice vertices of face `f` of the cell at `cell`, in order around the face.
pub fn face_cells(cell: [usize; 3], f: usize) -> [[usize; 3]; 4] {
    let a = f / 2;
    let (b, d) = ((a + 1) % 3, (a + 2) % 3);
    let corner = |ob: usize, od: usize| {
        let mut p = cell;
        p[a] += f % 2;
        p[b] += ob;
        p[d] += od;
        p
    };
    [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_view_is_x_right_z_up() {
        let c = Camera::new(View::Side);
        assert_eq!(c.project([2.0, 5.0, 3.0]), (2.0, 3.0));
        assert!(c.sees(normal(2)) && !c.sees(normal(3)) && !c.sees(normal(5)));
    }

    #[test]
    fn iso_view_sees_front_top_and_free_end() {
        let c = Camera::new(View::Iso);
        let seen: Vec<usize> = (0..6).filter(|&f| c.sees(normal(f))).collect();
        assert_eq!(seen, vec![1, 2, 5]);
        let (_, up) = c.project([0.0, 0.0, 1.0]);
        assert!(up > 0.0);
    }

    #[test]
    fn corners_lie_on_the_face() {
        for f in 0..6 {
            let corners = face_cells([1, 2, 3], f);
            let a = f / 2;
            let want = [1, 2, 3][a] + f % 2;
            assert!(corners.iter().all(|p| p[a] == want));
            let distinct: std::collections::BTreeSet<_> = corners.iter().collect();
            assert_eq!(distinct.len(), 4);
        }
        assert_eq!("side".parse::<View>(), Ok(View::Side));
        assert!("front"
            .parse::<View>()
            .unwrap_err()
            .contains("iso, side, top"));
    }
}
