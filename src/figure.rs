//! Figures and pages: plots drawn with plotters (one embedded font) and the self-contained
//! HTML page a report is rendered into.
pub mod html;
pub mod plot;
