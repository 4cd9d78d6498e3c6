//! The JSON form of a [`Report`]: keys in input order, built with serde's map serializer (no
//! sorted map in between), each uncomputable entry as `{"error": "..."}`.

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::{pair_name, Report};
use crate::stats::{Describe, Dunn, Kruskal, PAdjust, Shapiro, StatsError, Wilcoxon};

impl Report {
    /// The report as one pretty-printed JSON object (see the module docs for the shape).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report holds only strings and finite numbers")
    }
}

/// A map serialized from (key, value) pairs in the given order.
struct Ordered<K, V>(Vec<(K, V)>);

impl<K: Serialize, V: Serialize> Serialize for Ordered<K, V> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// A result, or `{"error": message}`.
struct Entry<'a, T>(&'a Result<T, StatsError>);

impl<T: Copy + Into<Json>> Serialize for Entry<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            Ok(v) => (*v).into().serialize(s),
            Err(e) => Ordered(vec![("error", e.to_string())]).serialize(s),
        }
    }
}

/// The JSON objects of the single results.
#[derive(serde::Serialize)]
#[serde(untagged)]
enum Json {
    Describe {
        n: usize,
        mean: f64,
        median: f64,
        std: f64,
        min: f64,
        max: f64,
        ci95: [f64; 2],
    },
    Shapiro {
        #[serde(rename = "W")]
        w: f64,
        p: f64,
    },
    Wilcoxon {
        statistic: f64,
        p: f64,
    },
    Kruskal {
        #[serde(rename = "H")]
        h: f64,
        p: f64,
    },
}

impl From<Describe> for Json {
    fn from(d: Describe) -> Json {
        let Describe {
            n,
            mean,
            median,
            std,
            min,
            max,
            ci95,
        } = d;
        Json::Describe {
            n,
            mean,
            median,
            std,
            min,
            max,
            ci95: [ci95.0, ci95.1],
        }
    }
}

impl From<Shapiro> for Json {
    fn from(r: Shapiro) -> Json {
        Json::Shapiro { w: r.w, p: r.p }
    }
}

impl From<Wilcoxon> for Json {
    fn from(r: Wilcoxon) -> Json {
        Json::Wilcoxon {
            statistic: r.statistic,
            p: r.p,
        }
    }
}

impl From<Kruskal> for Json {
    fn from(r: Kruskal) -> Json {
        Json::Kruskal { h: r.h, p: r.p }
    }
}

/// Dunn's adjusted p-values: {"none": {"A-B": p, ...}, "bonferroni": {...}, "holm": {...}}.
struct DunnJson<'a>(&'a Dunn, Vec<&'a str>);

impl Serialize for DunnJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let DunnJson(dunn, names) = self;
        let by_method = PAdjust::ALL.map(|method| {
            let pairs = dunn
                .pairs
                .iter()
                .zip(dunn.adjusted(method))
                .map(|(pair, p)| (pair_name(names[pair.i], names[pair.j]), p))
                .collect();
            (method.name(), Ordered(pairs))
        });
        Ordered(by_method.into()).serialize(s)
    }
}

impl Serialize for Report {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(None)?;
        let groups = self
            .groups
            .iter()
            .map(|g| (g.name.as_str(), Entry(&g.describe)))
            .collect();
        map.serialize_entry("groups", &Ordered(groups))?;
        let shapiro = self
            .groups
            .iter()
            .map(|g| (g.name.as_str(), Entry(&g.shapiro)))
            .collect();
        map.serialize_entry("shapiro", &Ordered(shapiro))?;
        if self.paired() && !self.wilcoxon.is_empty() {
            let pairs = self
                .wilcoxon
                .iter()
                .map(|p| (p.name.as_str(), Entry(&p.wilcoxon)))
                .collect();
            map.serialize_entry("wilcoxon", &Ordered(pairs))?;
        }
        if let Some(k) = &self.kruskal {
            map.serialize_entry("kruskal", &Entry(k))?;
        }
        match &self.dunn {
            Some(Ok(d)) => map.serialize_entry("dunn", &DunnJson(d, self.names()))?,
            Some(Err(e)) => {
                map.serialize_entry("dunn", &Ordered(vec![("error", e.to_string())]))?
            }
            None => {}
        }
        map.end()
    }
}
