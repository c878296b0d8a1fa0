//! `lucent bench`'s machinery: the thesis's published figures ([`thesis`]), statistics ([`stats`]),
//! the measurements themselves ([`measure`]), the speed-up against the reference renderer
//! ([`speedup`]), the estimator's noise at equal N ([`noise`]), the cost's growth with the
//! object count ([`scaling`]), a moving scene's error and frame time with and without temporal
//! reuse ([`motion`]), the Markdown/CSV/JSON reports
//! ([`report`]) and the pass-split chart ([`plot`]).

pub mod measure;
pub mod motion;
pub mod noise;
pub mod plot;
pub mod report;
pub mod scaling;
pub mod speedup;
pub mod stats;
pub mod thesis;
