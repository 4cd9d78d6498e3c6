//! A CPPN drawn as a graph, in SVG, by this program alone (no Graphviz): inputs on the left,
//! outputs on the right, every hidden node in the column of its depth (the longest path from an
//! input over enabled connections), nodes labelled with their activation, connections coloured
//! by sign and as wide as their weight; disabled connections are not drawn.

use std::collections::BTreeMap;
use std::fmt::Write;

use bha_evo::Genome;

/// Colour of connections with a positive weight.
const POSITIVE: &str = "#2a6fdb";
/// Colour of connections with a negative weight.
const NEGATIVE: &str = "#d1495b";

/// Where each node sits: column and row.
struct Layout {
    /// node key → (column, row within the column).
    at: BTreeMap<i64, (usize, usize)>,
    /// Nodes per column.
    heights: Vec<usize>,
}

/// The longest path from an input to each node, over enabled connections (inputs have depth 0);
/// a node in a cycle (recurrent genomes) keeps the depth it had when the cycle was met.
fn depths(genome: &Genome, inputs: &[i64]) -> BTreeMap<i64, usize> {
    let mut depth: BTreeMap<i64, usize> = inputs.iter().map(|&k| (k, 0)).collect();
    for node in genome.nodes.iter() {
        depth.entry(node.key).or_insert(1);
    }
    // Bellman-Ford style relaxation, at most one pass per node (terminates on cycles too).
    for _ in 0..depth.len() {
        let mut changed = false;
        for c in genome.connections.iter().filter(|c| c.enabled) {
            let (from, to) = c.key;
            let Some(&d) = depth.get(&from) else { continue };
            if from == to || inputs.contains(&to) {
                continue;
            }
            let entry = depth.entry(to).or_insert(1);
            if *entry < d + 1 {
                *entry = d + 1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    depth
}

fn layout(genome: &Genome, inputs: &[i64], outputs: &[i64]) -> Layout {
    let depth = depths(genome, inputs);
    let deepest_hidden = depth
        .iter()
        .filter(|(k, _)| !outputs.contains(k))
        .map(|(_, &d)| d)
        .max()
        .unwrap_or(0);
    let output_column = deepest_hidden + 1;
    let mut columns: Vec<Vec<i64>> = vec![Vec::new(); output_column + 1];
    for (&key, &d) in &depth {
        let column = if outputs.contains(&key) {
            output_column
        } else {
            d
        };
        columns[column].push(key);
    }
    let mut at = BTreeMap::new();
    for (c, keys) in columns.iter().enumerate() {
        for (r, &k) in keys.iter().enumerate() {
            at.insert(k, (c, r));
        }
    }
    Layout {
        at,
        heights: columns.iter().map(Vec::len).collect(),
    }
}

/// Escapes text for SVG.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The SVG of `genome`, a CPPN whose inputs are named `input_names` (keys −1, −2, …) and whose
/// outputs are named `output_names` (keys 0, 1, …).
pub fn cppn_svg(genome: &Genome, input_names: &[&str], output_names: &[&str]) -> String {
    let inputs: Vec<i64> = (1..=input_names.len() as i64).map(|k| -k).collect();
    let outputs: Vec<i64> = (0..output_names.len() as i64).collect();
    let layout = layout(genome, &inputs, &outputs);
    let (column_w, row_h, margin, radius) = (150.0, 64.0, 48.0, 18.0);
    let tallest = layout.heights.iter().copied().max().unwrap_or(1).max(1);
    // Room on the right for the output labels.
    let width = margin * 2.0 + 60.0 + column_w * (layout.heights.len().max(2) - 1) as f64;
    let height = margin * 2.0 + row_h * (tallest - 1) as f64;
    let position = |key: i64| -> Option<(f64, f64)> {
        let &(c, r) = layout.at.get(&key)?;
        let offset = (tallest - layout.heights[c]) as f64 * row_h / 2.0;
        Some((
            margin + c as f64 * column_w,
            margin + offset + r as f64 * row_h,
        ))
    };
    let heaviest = genome
        .connections
        .iter()
        .filter(|c| c.enabled)
        .map(|c| c.weight.abs())
        .filter(|w| w.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-12);
    let mut svg = String::new();
    let _ = write!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width:.0} {height:.0}" width="{width:.0}" height="{height:.0}" font-family="sans-serif" font-size="11">"#
    );
    svg.push_str(r##"<rect width="100%" height="100%" fill="#fff"/>"##);
    for c in genome.connections.iter().filter(|c| c.enabled) {
        let (from, to) = c.key;
        let (Some((x1, y1)), Some((x2, y2))) = (position(from), position(to)) else {
            continue;
        };
        let colour = if c.weight >= 0.0 { POSITIVE } else { NEGATIVE };
        let w = if c.weight.is_finite() {
            0.6 + 4.0 * (c.weight.abs() / heaviest).min(1.0)
        } else {
            4.6
        };
        if from == to {
            let _ = write!(
                svg,
                r#"<path d="M{x1:.1},{:.1} a12,12 0 1,1 1,0" fill="none" stroke="{colour}" stroke-width="{w:.2}"><title>{from} → {to}: weight {:.4}</title></path>"#,
                y1 - radius,
                c.weight
            );
            continue;
        }
        let _ = write!(
            svg,
            r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="{colour}" stroke-width="{w:.2}" stroke-opacity="0.8"><title>{from} → {to}: weight {:.4}</title></line>"#,
            c.weight
        );
    }
    let mut node = |key: i64, label: &str, fill: &str, tip: &str| {
        let Some((x, y)) = position(key) else { return };
        let _ = write!(
            svg,
            r##"<g><title>{}</title><circle cx="{x:.1}" cy="{y:.1}" r="{radius}" fill="{fill}" stroke="#333"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text></g>"##,
            escape(tip),
            y + 4.0,
            escape(label)
        );
    };
    for (i, &k) in inputs.iter().enumerate() {
        node(
            k,
            input_names[i],
            "#e8f0e0",
            &format!("input {k}: {}", input_names[i]),
        );
    }
    for n in genome.nodes.iter() {
        let activation = n.activation.name();
        let tip = format!(
            "node {}: {activation}, bias {:.4}, response {:.4}, {}",
            n.key,
            n.bias,
            n.response,
            n.aggregation.name()
        );
        let output = usize::try_from(n.key)
            .ok()
            .and_then(|i| output_names.get(i).filter(|_| outputs.contains(&n.key)));
        match output {
            Some(name) => node(
                n.key,
                activation,
                "#fde8c8",
                &format!("output {name}; {tip}"),
            ),
            None => node(n.key, activation, "#eef2f7", &tip),
        }
    }
    for (i, &k) in outputs.iter().enumerate() {
        if let Some((x, y)) = position(k) {
            let _ = write!(
                svg,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="start">{}</text>"#,
                x + radius + 4.0,
                y + 4.0,
                escape(output_names[i])
            );
        }
    }
    svg.push_str("</svg>");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;
    use bha_evo::{Activation, Aggregation, ConnectionGene, NodeGene};

    fn node(key: i64, activation: Activation) -> NodeGene {
        NodeGene {
            key,
            bias: 0.0,
            response: 1.0,
            activation,
            aggregation: Aggregation::Sum,
        }
    }

    fn link(from: i64, to: i64, weight: f64, enabled: bool) -> ConnectionGene {
        ConnectionGene {
            key: (from, to),
            weight,
            enabled,
        }
    }

    fn genome() -> Genome {
        let mut g = Genome::empty(7);
        g.nodes.insert(node(0, Activation::Sin));
        g.nodes.insert(node(5, Activation::Gauss));
        g.connections.insert(link(-1, 5, 1.5, true));
        g.connections.insert(link(5, 0, -0.5, true));
        g.connections.insert(link(-2, 0, 3.0, false));
        g
    }

    #[test]
    fn hidden_nodes_sit_between_inputs_and_outputs() {
        let g = genome();
        let l = layout(&g, &[-1, -2, -3, -4], &[0]);
        assert_eq!(l.at[&-1].0, 0);
        assert_eq!(l.at[&5].0, 1);
        assert_eq!(l.at[&0].0, 2);
    }

    #[test]
    fn the_svg_labels_activations_and_hides_disabled_connections() {
        let svg = cppn_svg(&genome(), &["x", "y", "z", "material"], &["phase"]);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert!(svg.contains(">gauss<") && svg.contains(">sin<"), "{svg}");
        assert!(svg.contains(">material<") && svg.contains(">phase<"));
        // Two enabled connections, one positive and one negative; the disabled one is absent.
        assert_eq!(svg.matches("<line").count(), 2);
        assert!(svg.contains(POSITIVE) && svg.contains(NEGATIVE));
        assert!(!svg.contains("-2 → 0"));
    }
}
