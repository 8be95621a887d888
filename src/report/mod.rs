//! Reports: summary JSON, SVG plots, self-contained HTML.
