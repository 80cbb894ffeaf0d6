//! The node table: IMU models at calibration temperatures (docs/temperature.md §3.1).
//!
//! Storage is fixed-capacity ([`MAX_NODES`] nodes × 24 parameters, about 3 KiB), so the table and
//! every model built from it live without allocation; only fitting the least-squares and RBF
//! models allocates, once, at construction (through `alloc`, available without `std`).

use sins_model::{Celsius, ImuModel, TemperatureNode, TriadModel};

use crate::error::{Error, Result};
use crate::params::ParameterSet;

/// The table's capacity.
pub const MAX_NODES: usize = 16;
/// Nodes closer than this \[°C\] are merged (or refused): docs/temperature.md §3.1.
pub const MIN_NODE_SPACING_C: f64 = 0.5;
/// Absolute zero \[°C\]: no node below it.
pub const ABSOLUTE_ZERO_C: f64 = -273.15;
/// The hottest accepted node \[°C\] (far above any IMU's operating range).
pub const MAX_NODE_TEMPERATURE_C: f64 = 1000.0;

/// What to do with nodes closer than [`MIN_NODE_SPACING_C`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CloseNodes {
    /// Average them into one node (temperature and every parameter), as docs/temperature.md §3.1, and count
    /// them ([`NodeTable::merged`]). The default. A chain of close nodes that spans more than
    /// the spacing is refused ([`Error::AmbiguousMerge`]).
    #[default]
    Merge,
    /// Refuse the table with [`Error::NodesTooClose`].
    Refuse,
}

/// A validated node table: at least two nodes, sorted, spaced by at least 0.5 °C, finite.
///
/// Parameters outside the [`ParameterSet`] are replaced by their mean over the nodes, so every
/// model built on the table holds them constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeTable {
    len: usize,
    temperatures_c: [f64; MAX_NODES],
    params: [[f64; 24]; MAX_NODES],
    varying: ParameterSet,
    /// Input nodes merged into others (0 when every node was kept).
    merged: usize,
}

impl NodeTable {
    /// Builds the table. Errors: too few or too many nodes, a non-finite temperature, close nodes
    /// with [`CloseNodes::Refuse`]. The models are valid by construction (`ImuModel`).
    pub fn new(
        nodes: &[TemperatureNode],
        varying: ParameterSet,
        close: CloseNodes,
    ) -> Result<Self> {
        if nodes.len() > MAX_NODES {
            return Err(Error::TooManyNodes {
                max: MAX_NODES,
                found: nodes.len(),
            });
        }
        let mut temps = [0.0; MAX_NODES];
        let mut params = [[0.0; 24]; MAX_NODES];
        for (index, node) in nodes.iter().enumerate() {
            let t = node.temperature.degrees();
            if !t.is_finite() {
                return Err(Error::NonFiniteTemperature { index, value: t });
            }
            if !(ABSOLUTE_ZERO_C..=MAX_NODE_TEMPERATURE_C).contains(&t) {
                return Err(Error::TemperatureOutOfRange { index, value: t });
            }
            temps[index] = t;
            params[index] = node.model.params();
        }
        // Insertion sort by temperature (at most 16 nodes; no allocation).
        let n = nodes.len();
        for i in 1..n {
            let mut j = i;
            while j > 0 && temps[j - 1] > temps[j] {
                temps.swap(j - 1, j);
                params.swap(j - 1, j);
                j -= 1;
            }
        }
        // Merge groups of close nodes: each group is averaged (a group of one is copied exactly:
        // v / 1 + 0 is v). A group must fit within the spacing itself: a chain of nodes each
        // close to the next but spanning more is refused rather than collapsed into one.
        let mut len = 0;
        let mut merged = 0;
        let mut i = 0;
        while i < n {
            let mut j = i + 1;
            while j < n && temps[j] - temps[j - 1] < MIN_NODE_SPACING_C {
                if close == CloseNodes::Refuse {
                    return Err(Error::NodesTooClose {
                        first_c: temps[j - 1],
                        second_c: temps[j],
                        min_spacing_c: MIN_NODE_SPACING_C,
                    });
                }
                j += 1;
            }
            if temps[j - 1] - temps[i] >= MIN_NODE_SPACING_C {
                return Err(Error::AmbiguousMerge {
                    first_c: temps[i],
                    last_c: temps[j - 1],
                    count: j - i,
                    min_spacing_c: MIN_NODE_SPACING_C,
                });
            }
            let count = (j - i) as f64;
            let t = temps[i..j].iter().sum::<f64>() / count;
            let mut p = [0.0; 24];
            for row in &params[i..j] {
                for (acc, v) in p.iter_mut().zip(row) {
                    *acc += v / count;
                }
            }
            temps[len] = t;
            params[len] = p;
            merged += j - i - 1;
            len += 1;
            i = j;
        }
        // Groups are separated by gaps of at least the spacing and each mean lies within its
        // group, so the merged nodes are spaced by at least the spacing too.
        let mut table = Self {
            len,
            temperatures_c: temps,
            params,
            varying,
            merged,
        };
        if len < 2 {
            return Err(Error::TooFewNodes {
                what: "a node table",
                needed: 2,
                found: len,
            });
        }
        // Constant parameters: the mean over the nodes.
        for index in 0..24 {
            if !varying.contains(index) {
                let mean = (0..len).map(|k| table.params[k][index]).sum::<f64>() / len as f64;
                for k in 0..len {
                    table.params[k][index] = mean;
                }
            }
        }
        // The constant model must itself be valid (e.g. mean scale factors positive).
        table.node_model(0)?;
        Ok(table)
    }

    /// The nodes as tabulated (constant parameters at their mean).
    pub fn nodes(&self) -> impl Iterator<Item = TemperatureNode> + '_ {
        (0..self.len).filter_map(move |k| {
            self.node_model(k)
                .ok()
                .map(|m| TemperatureNode::new(Celsius(self.temperatures_c[k]), m))
        })
    }

    /// How many input nodes were merged into others ([`CloseNodes::Merge`]); report it.
    pub fn merged(&self) -> usize {
        self.merged
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Always false: a table has at least two nodes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Node temperatures \[°C\], increasing.
    pub fn temperatures_c(&self) -> &[f64] {
        &self.temperatures_c[..self.len]
    }
    /// The 24 parameters of node `k` (constant ones already at their mean), or `None` beyond the
    /// last node.
    pub fn params(&self, k: usize) -> Option<&[f64; 24]> {
        (k < self.len).then(|| &self.params[k])
    }
    /// The 24 parameters of node `k < len` (the models' internal access; `k` is taken modulo the
    /// capacity, so it never panics).
    #[inline]
    pub(crate) fn row(&self, k: usize) -> &[f64; 24] {
        &self.params[k % MAX_NODES]
    }
    /// The value of parameter `index` at every node.
    pub fn column(&self, index: usize) -> [f64; MAX_NODES] {
        core::array::from_fn(|k| {
            if k < self.len {
                self.params[k][index]
            } else {
                0.0
            }
        })
    }
    /// The parameters that vary with temperature.
    pub fn varying(&self) -> ParameterSet {
        self.varying
    }
    /// The lowest and highest node temperature.
    pub fn range_c(&self) -> (f64, f64) {
        (self.temperatures_c[0], self.temperatures_c[self.len - 1])
    }
    /// The model of node `k` as tabulated (constant parameters at their mean).
    pub fn node_model(&self, k: usize) -> Result<ImuModel> {
        if k >= self.len {
            return Err(Error::NodeIndex {
                index: k,
                len: self.len,
            });
        }
        let p = &self.params[k];
        let gyro: [f64; 12] = core::array::from_fn(|i| p[i]);
        let accel: [f64; 12] = core::array::from_fn(|i| p[12 + i]);
        Ok(ImuModel::new(
            TriadModel::from_params(&gyro)?,
            TriadModel::from_params(&accel)?,
        ))
    }
    /// The table without node `k` (for leave-one-out cross-validation).
    pub fn without(&self, k: usize) -> Result<Self> {
        if k >= self.len {
            return Err(Error::NodeIndex {
                index: k,
                len: self.len,
            });
        }
        let mut nodes = [TemperatureNode::default(); MAX_NODES];
        let mut n = 0;
        for j in (0..self.len).filter(|&j| j != k) {
            nodes[n] = TemperatureNode::new(Celsius(self.temperatures_c[j]), self.node_model(j)?);
            n += 1;
        }
        Self::new(&nodes[..n], self.varying, CloseNodes::Refuse)
    }
}
