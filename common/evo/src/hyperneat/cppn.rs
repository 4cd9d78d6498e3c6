//! What the substrate needs from a CPPN: a function of four coordinates.

/// A compositional pattern-producing network queried with `(x_src, y_src, x_dst, y_dst)` for a
/// link and `(x_dst, y_dst, 0, 0)` for a neuron's bias. Any `FnMut([f64; 4]) -> f64` is one, so
/// tests can hand-build CPPNs; the evolved NEAT networks implement it too.
pub trait Cppn {
    /// The CPPN's output for one query.
    fn query(&mut self, input: [f64; 4]) -> f64;
}

impl<F: FnMut([f64; 4]) -> f64> Cppn for F {
    fn query(&mut self, input: [f64; 4]) -> f64 {
        self(input)
    }
}

impl Cppn for crate::controller::NeatController {
    /// The raw network output: a weight or bias to map, not a phase offset to clamp.
    fn query(&mut self, input: [f64; 4]) -> f64 {
        self.query_raw(input)
    }
}
