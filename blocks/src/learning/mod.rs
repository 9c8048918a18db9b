//! Learning blocks.

use pa_graph_engine::Registry;

pub mod afo_bank;
pub mod basis;
pub mod dmp_history;
pub mod force_rbf;
pub mod frequency_extractor;
pub mod period_estimate;
pub mod period_mean;
pub mod periodic_dmp;
pub mod reseeded_frequency;
pub mod savgol;
pub mod sliding_variance;
pub mod zero_crossing_frequency;

/// Registers the learning blocks.
pub fn register(r: &mut Registry) {
    r.add::<afo_bank::AfoBankBlock>();
    r.add::<force_rbf::ForceRbfBlock>();
    r.add::<frequency_extractor::FrequencyExtractorBlock>();
    r.add::<periodic_dmp::PeriodicDmpBlock>();
    r.add::<reseeded_frequency::ReseededFrequencyBlock>();
    r.add::<zero_crossing_frequency::ZeroCrossingFrequencyBlock>();
}
