//! `sttw terrain show|gen|list`: look at terrains, make new ones.

use super::terrain_arg::{load_terrain, terrain_file};
use crate::files::{check_distinct, write_bytes};
use crate::plot::terrain_map::draw_terrain_map;
use anyhow::{bail, Result};
use std::path::{Path, PathBuf};
use sttw_core::terrain::generator::generate_version;
use sttw_core::terrain::{BUILTIN_NAMES, GENERATOR_VERSION};

#[derive(Debug, clap::Subcommand)]
pub enum TerrainCommand {
    /// Draw a terrain's map (and print a summary).
    Show {
        /// Built-in name or terrain JSON file.
        terrain: String,
        /// Write the map to this PNG (a path ending in .png).
        #[arg(long, value_parser = crate::files::png_path)]
        png: Option<PathBuf>,
        /// Print the terrain as JSON (the format `--terrain FILE` reads).
        #[arg(long)]
        json: bool,
    },
    /// Generate a random runway of the paper's kinds (deterministic per seed).
    Gen {
        /// The generator's seed (any u64: each gives its own runway).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// 0 (easy: wide roads, gentle offsets) … 1 (hard: narrow, gates,
        /// occluders): a finite number in [0, 1], the generator's scale.
        #[arg(long, default_value_t = 0.5, value_parser = difficulty)]
        difficulty: f64,
        /// Write the JSON here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also draw its map to this PNG (a path ending in .png).
        #[arg(long, value_parser = crate::files::png_path)]
        png: Option<PathBuf>,
        /// The generator's version (1: the frozen splits' runways; the
        /// default, the newest, adds the feature families).
        #[arg(long, default_value_t = GENERATOR_VERSION, value_parser = generator_version)]
        generator_version: u32,
    },
    /// List the built-in terrains.
    List,
}

/// `--generator-version`: 1 to [`GENERATOR_VERSION`].
pub fn generator_version(text: &str) -> Result<u32, String> {
    crate::files::count_in(text, 1, u64::from(GENERATOR_VERSION), "generator versions").map(|v| v as u32)
}

/// `--difficulty`: the generator's scale, [0, 1].
fn difficulty(text: &str) -> Result<f64, String> {
    crate::files::finite_in(text, 0.0, 1.0, "(0 easy, 1 hard)")
}

pub fn run(cmd: &TerrainCommand) -> Result<()> {
    match cmd {
        TerrainCommand::Show { terrain, png, json } => {
            if let Some(p) = png {
                let inputs: Vec<(&str, &Path)> =
                    terrain_file(terrain).map(|t| ("terrain file", t)).into_iter().collect();
                check_distinct(&inputs, &[("--png", p)])?;
            }
            let t = load_terrain(terrain)?;
            if *json {
                println!("{}", t.to_json());
            } else {
                let s = t.spec();
                println!(
                    "{}: {} runway pieces, {} obstacles, start ({:.2}, {:.2}) m, finish at x = {:.1} m, time limit {:.1} s",
                    s.name,
                    s.pieces.len(),
                    s.obstacles.len(),
                    s.start.x_m,
                    s.start.y_m,
                    s.finish_x_m,
                    s.time_limit_s
                );
                if !s.notes.is_empty() {
                    println!("notes: {}", s.notes);
                }
            }
            if let Some(p) = png {
                draw_terrain_map(&t, p, &[])?;
                if !*json {
                    println!("map written to {}", p.display());
                }
            }
        }
        TerrainCommand::Gen { seed, difficulty, out, png, generator_version } => {
            if !(0.0..=1.0).contains(difficulty) {
                bail!("--difficulty must lie in [0, 1], got {difficulty}");
            }
            if let (Some(o), Some(p)) = (out, png) {
                check_distinct(&[], &[("--out", o), ("--png", p)])?;
            }
            let Some(t) = generate_version(*generator_version, *seed, *difficulty) else {
                bail!("--generator-version {generator_version}: this build has versions 1 to {GENERATOR_VERSION}");
            };
            match out {
                Some(p) => {
                    write_bytes(p, t.to_json().as_bytes(), "the terrain")?;
                    println!("terrain written to {}", p.display());
                }
                None => println!("{}", t.to_json()),
            }
            if let Some(p) = png {
                draw_terrain_map(&t, p, &[])?;
            }
        }
        TerrainCommand::List => {
            for name in BUILTIN_NAMES {
                let t = load_terrain(name)?;
                println!("{name:10} finish {:6.1} m, limit {:5.1} s", t.finish_x_m(), t.time_limit_s());
            }
        }
    }
    Ok(())
}
