//! Output writers: SVG charts, CSV and Markdown for single runs and comparisons.

pub mod case;
pub mod compare;
pub mod csv;
pub mod files;
pub mod html;
pub mod labels;
pub mod run;
pub mod study;
pub mod svg;

pub use files::{FILES, REPORT_HTML, REPORT_MD};
