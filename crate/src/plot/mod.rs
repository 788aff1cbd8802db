//! PNG plots for the CLI (native only).
