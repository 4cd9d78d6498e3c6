//! The morphology prepared for drawing: voxels in simulation order, their colours, the rest
//! shape, and the faces of any shape in view space.

use bha_sim::builtin::{ACTIVE_ID, PASSIVE_ID};
use bha_sim::engine::StepView;
use bha_sim::{Morphology, World};
use plotters::style::RGBColor;

use super::projection::{face_cells, normal, Camera, Face, V3};
use super::scene::{Legend, Scene};
use super::{period, Colouring, RenderOptions};
use crate::figures::chart::Fonts;
use crate::figures::palette;
use crate::figures::FigureError;

/// Where the fixed wall stands: the box x ∈ [−0.6, −0.1] voxel lengths, a little wider and
/// taller than the lattice.
const WALL_X: (f64, f64) = (-0.6, -0.1);
const WALL_OVERHANG: f64 = 0.4;
/// Margin around the rest shape and wall, as a share of their larger screen extent.
pub(crate) const FRAME_PAD: f64 = 0.1;

/// Voxel centres and sizes, in voxel lengths, in simulation order.
#[derive(Clone, Debug)]
pub(crate) struct Shape {
    pub centres: Vec<V3>,
    pub sizes: Vec<f64>,
    pub step: u64,
    pub t_s: f64,
}

impl Shape {
    /// The shape an engine view shows, converted to voxel lengths (`voxel_size_m` = L).
    pub fn from_view(view: &StepView<'_>, voxel_size_m: f64) -> Shape {
        Shape {
            centres: view
                .positions_m
                .iter()
                .map(|p| {
                    [
                        p[0] / voxel_size_m,
                        p[1] / voxel_size_m,
                        p[2] / voxel_size_m,
                    ]
                })
                .collect(),
            sizes: view.sizes_m.iter().map(|s| s / voxel_size_m).collect(),
            step: view.step,
            t_s: view.t_s,
        }
    }
}

/// A morphology ready to draw.
#[derive(Clone, Debug)]
pub(crate) struct Model {
    name: String,
    dims: [usize; 3],
    cells: Vec<u8>,
    coords: Vec<[usize; 3]>,
    colours: Vec<RGBColor>,
    rest: Shape,
    camera: Camera,
    cut_y: usize,
}

impl Model {
    /// Checks the phase field against the world and prepares the voxels.
    pub fn new(
        m: &Morphology,
        world: &World,
        offsets: &[f64],
        options: &RenderOptions,
    ) -> Result<Model, FigureError> {
        if offsets.len() != world.cell_count() {
            return Err(FigureError::Invalid(format!(
                "{} phase offsets for the {} cells of {}",
                offsets.len(),
                world.cell_count(),
                m.name
            )));
        }
        if let Some(i) = offsets.iter().position(|v| !v.is_finite()) {
            let [x, y, z] = m.coords(i);
            return Err(FigureError::Invalid(format!(
                "phase offset {i} (cell x {x}, y {y}, z {z}) is {}",
                offsets[i]
            )));
        }
        let unit = period(options.settings.phase_unit);
        let cells_of_voxels = world.voxel_cells();
        let coords: Vec<[usize; 3]> = cells_of_voxels.iter().map(|&i| m.coords(i)).collect();
        let colours = cells_of_voxels
            .iter()
            .map(|&i| match (m.cells[i], options.colouring) {
                (PASSIVE_ID, _) => palette::PASSIVE,
                (ACTIVE_ID, Colouring::Material) => palette::CONTRACTILE,
                (ACTIVE_ID, Colouring::Phase) => palette::cyclic(offsets[i] / unit),
                _ => palette::OTHER_MATERIAL,
            })
            .collect();
        let rest = Shape {
            centres: coords
                .iter()
                .map(|c| [c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5])
                .collect(),
            sizes: vec![1.0; coords.len()],
            step: 0,
            t_s: 0.0,
        };
        Ok(Model {
            name: options.label.clone().unwrap_or_else(|| m.name.clone()),
            dims: m.dims,
            cells: m.cells.clone(),
            coords,
            colours,
            rest,
            camera: Camera::new(options.view),
            cut_y: options.cut_front_layers.min(m.dims[1].saturating_sub(1)),
        })
    }

    /// True if voxel `v` is drawn (not in front of the section plane).
    fn shown(&self, v: usize) -> bool {
        self.coords[v][1] >= self.cut_y
    }

    /// True if the lattice cell next to voxel `v` across face `f` holds a drawn voxel (the
    /// face is inside the body and never drawn).
    fn inner_face(&self, v: usize, f: usize) -> bool {
        let mut c = [
            self.coords[v][0] as i64,
            self.coords[v][1] as i64,
            self.coords[v][2] as i64,
        ];
        c[f / 2] += if f & 1 == 0 { -1 } else { 1 };
        let inside = (0..3).all(|a| c[a] >= 0 && (c[a] as usize) < self.dims[a]);
        inside && (c[1] as usize) >= self.cut_y && {
            let [nx, ny, _] = self.dims;
            self.cells[c[0] as usize + nx * (c[1] as usize + ny * c[2] as usize)] != 0
        }
    }

    /// Index of lattice vertex (x, y, z), 0 ≤ x ≤ nx, ….
    fn vertex(&self, p: [usize; 3]) -> usize {
        let [nx, ny, _] = self.dims;
        p[0] + (nx + 1) * (p[1] + (ny + 1) * p[2])
    }

    /// The drawn position of every lattice vertex: the mean, over the drawn voxels that share
    /// it, of that voxel's corner (its size, about its centre displaced from rest by
    /// `exaggeration` times the true displacement). Neighbours share their corners, so the
    /// surface stays closed and shows bending instead of cubes drifting apart.
    fn vertices(&self, shape: &Shape, exaggeration: f64) -> Vec<V3> {
        let [nx, ny, nz] = self.dims;
        let mut sum = vec![[0.0; 3]; (nx + 1) * (ny + 1) * (nz + 1)];
        let mut count = vec![0u32; sum.len()];
        for v in (0..self.coords.len()).filter(|&v| self.shown(v)) {
            let (p, r) = (shape.centres[v], self.rest.centres[v]);
            let c: V3 = std::array::from_fn(|a| r[a] + exaggeration * (p[a] - r[a]));
            let half = shape.sizes[v] / 2.0;
            for corner in 0..8 {
                let d = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
                let lattice: [usize; 3] = std::array::from_fn(|a| self.coords[v][a] + d[a]);
                let i = self.vertex(lattice);
                for a in 0..3 {
                    sum[i][a] += c[a] + if d[a] == 1 { half } else { -half };
                }
                count[i] += 1;
            }
        }
        sum.iter()
            .zip(&count)
            .map(|(s, &n)| {
                let n = f64::from(n.max(1));
                [s[0] / n, s[1] / n, s[2] / n]
            })
            .collect()
    }

    /// The visible outer faces of a shape, shaded, sorted back to front.
    fn faces(&self, shape: &Shape, exaggeration: f64, colours: &[RGBColor]) -> Vec<Face> {
        let vertices = self.vertices(shape, exaggeration);
        let mut faces = Vec::new();
        for v in (0..self.coords.len()).filter(|&v| self.shown(v)) {
            for f in (0..6).filter(|&f| self.camera.sees(normal(f)) && !self.inner_face(v, f)) {
                let corners = face_cells(self.coords[v], f).map(|p| vertices[self.vertex(p)]);
                faces.push(self.face(corners, f, colours[v]));
            }
        }
        faces.sort_by(|a, b| a.depth.total_cmp(&b.depth));
        faces
    }

    fn face(&self, corners: [V3; 4], f: usize, colour: RGBColor) -> Face {
        let mid = corners.iter().fold([0.0; 3], |s, p| {
            [s[0] + p[0] / 4.0, s[1] + p[1] / 4.0, s[2] + p[2] / 4.0]
        });
        Face {
            corners: corners.map(|p| self.camera.project(p)),
            depth: self.camera.depth(mid),
            colour: palette::shade(colour, self.camera.brightness(normal(f))),
        }
    }

    /// The visible faces of the fixed wall at x = 0.
    fn wall(&self) -> Vec<Face> {
        let [_, ny, nz] = self.dims;
        let lo = [WALL_X.0, -WALL_OVERHANG, -WALL_OVERHANG];
        let hi = [
            WALL_X.1,
            ny as f64 + WALL_OVERHANG,
            nz as f64 + WALL_OVERHANG,
        ];
        let mut faces: Vec<Face> = (0..6)
            .filter(|&f| self.camera.sees(normal(f)))
            .map(|f| {
                let a = f / 2;
                let (b, d) = ((a + 1) % 3, (a + 2) % 3);
                let side = if f & 1 == 0 { lo[a] } else { hi[a] };
                let corner = |u: f64, w: f64| {
                    let mut p = [0.0; 3];
                    p[a] = side;
                    p[b] = u;
                    p[d] = w;
                    p
                };
                let corners = [
                    corner(lo[b], lo[d]),
                    corner(hi[b], lo[d]),
                    corner(hi[b], hi[d]),
                    corner(lo[b], hi[d]),
                ];
                Face {
                    corners: corners.map(|p| self.camera.project(p)),
                    depth: self.camera.depth(corners[0]),
                    colour: palette::shade(palette::WALL, self.camera.brightness(normal(f))),
                }
            })
            .collect();
        faces.sort_by(|a, b| a.depth.total_cmp(&b.depth));
        faces
    }

    /// Screen bounds [x0, x1, y0, y1]: those of the rest shape and the wall, widened by
    /// [`FRAME_PAD`], then grown to hold every given shape. A deformed shape that stays within
    /// the margin is drawn in the same frame as the rest shape, so renders compare pixel for
    /// pixel.
    pub fn bounds<'a>(
        &self,
        shapes: impl Iterator<Item = &'a Shape>,
        options: &RenderOptions,
    ) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut add = |faces: &[Face]| {
            for &(x, y) in faces.iter().flat_map(|f| f.corners.iter()) {
                b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
            }
        };
        add(&self.faces(&self.rest, 1.0, &self.colours));
        add(&self.wall());
        let pad = FRAME_PAD * (b[1] - b[0]).max(b[3] - b[2]);
        b = [b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad];
        let mut add = |faces: &[Face]| {
            for &(x, y) in faces.iter().flat_map(|f| f.corners.iter()) {
                b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
            }
        };
        for shape in shapes {
            add(&self.faces(shape, options.exaggeration, &self.colours));
        }
        b
    }

    /// The tip's (last voxel's) z displacement from rest, in voxel lengths (true scale).
    fn tip_dz(&self, shape: &Shape) -> f64 {
        let last = self.rest.centres.len() - 1;
        shape.centres[last][2] - self.rest.centres[last][2]
    }

    /// The scene of one shape (`None`: the rest shape) in fixed screen bounds. `fitness` is the
    /// run's fitness (voxel lengths) when `shape` is its last step: the annotation then states it,
    /// as every table reports it.
    pub fn scene(
        &self,
        shape: Option<&Shape>,
        bounds: [f64; 4],
        steps: u64,
        fitness: Option<f64>,
        options: &RenderOptions,
    ) -> Scene {
        let grey = vec![palette::REST_OUTLINE; self.colours.len()];
        let (faces, outline, subtitle) = match shape {
            None => (
                self.faces(&self.rest, 1.0, &self.colours),
                Vec::new(),
                "rest shape".to_string(),
            ),
            Some(s) => {
                let outline = if options.show_rest {
                    self.faces(&self.rest, 1.0, &grey)
                        .into_iter()
                        .map(|f| f.corners)
                        .collect()
                } else {
                    Vec::new()
                };
                // The fitness measures the tip between the run's first and last trace entries;
                // the picture's own displacement is from the rest shape, and is named so.
                let mut text = match fitness {
                    Some(f) => format!(
                        "step {} of {steps} (t = {:.4} s): fitness {f:+.5} voxel lengths; last \
                         voxel \u{394}z from rest {:+.4}",
                        s.step,
                        s.t_s,
                        self.tip_dz(s)
                    ),
                    None => format!(
                        "step {} of {steps} (t = {:.4} s): last voxel \u{394}z from rest {:+.4} \
                         voxel lengths",
                        s.step,
                        s.t_s,
                        self.tip_dz(s)
                    ),
                };
                if options.exaggeration != 1.0 {
                    text.push_str(&format!(
                        ", displacements drawn \u{d7}{}",
                        options.exaggeration
                    ));
                }
                (
                    self.faces(s, options.exaggeration, &self.colours),
                    outline,
                    text,
                )
            }
        };
        let [nx, ny, nz] = self.dims;
        let subtitle = match self.cut_y {
            0 => subtitle,
            1 => format!("{subtitle}; front layer (y = 0) cut away"),
            n => format!("{subtitle}; front {n} layers (y < {n}) cut away"),
        };
        Scene {
            title: format!(
                "{} ({nx}\u{d7}{ny}\u{d7}{nz}), {} view, {} profile",
                self.name,
                options.view.name(),
                options.settings.profile.name()
            ),
            subtitle,
            wall: self.wall(),
            outline,
            faces,
            bounds,
            legend: Legend {
                colouring: options.colouring,
                phase_unit: options.settings.phase_unit,
                rest_shown: shape.is_some() && options.show_rest,
                view: options.view,
            },
            fonts: Fonts {
                base: options.font_px,
            },
        }
    }
}
