//! `--emit snakemake DIR`: a Snakefile that runs the same cell commands as the local sweep (one
//! job per cell, its output the cell's `run.h5`) and then `dempipe sweep --summarize`, so the
//! sweep runs on a cluster through Snakemake's executors (Slurm, Kubernetes) with no change to
//! dempipe. The binary is a config default, replaced with `--config dempipe=PATH`.

use super::run::{Layout, Prepared};
use super::Sweep;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;

/// A Python string literal.
fn py(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '\\' => o.push_str("\\\\"),
            '"' => o.push_str("\\\""),
            '\n' => o.push_str("\\n"),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

fn abs(p: &Path) -> Result<String> {
    Ok(std::path::absolute(p)
        .with_context(|| format!("cannot make {} absolute", p.display()))?
        .display()
        .to_string())
}

/// The Snakefile text. `out` is the output root the sweep was given (its directory is
/// `<out>/<sweep name>`), `exe` the default binary.
pub fn snakefile(
    sweep: &Sweep,
    layout: &Layout,
    out: &Path,
    cells: &[Prepared],
    exe: &Path,
) -> Result<String> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Snakemake workflow of the dempipe sweep {}, made by `dempipe sweep --emit snakemake`.",
        sweep.name
    );
    s.push_str(
        "# One job per cell runs the same command as the local `dempipe sweep` (its output is the\n\
         # cell's run.h5); the last job writes summary.parquet with `dempipe sweep --summarize`.\n\
         #\n\
         #   snakemake -s Snakefile --cores 8\n\
         #   snakemake -s Snakefile --executor slurm --jobs 100 \\\n\
         #       --default-resources slurm_partition=NAME runtime=240   (snakemake-executor-plugin-slurm)\n\
         #\n\
         # Another dempipe binary (for instance the one installed on the compute nodes):\n\
         #   --config dempipe=/path/to/dempipe\n\
         # A failed cell stops the summary; `--keep-going` runs the other cells regardless.\n\n",
    );
    let _ = writeln!(s, "config.setdefault(\"dempipe\", {})\n", py(&abs(exe)?));
    let _ = writeln!(s, "SWEEP = {}", py(&abs(&sweep.path)?));
    let _ = writeln!(s, "OUT = {}", py(&abs(out)?));
    let _ = writeln!(s, "CELLS = {}", py(&abs(&layout.cells)?));
    let _ = writeln!(s, "RUNS = {}", py(&abs(&layout.runs)?));
    let _ = writeln!(
        s,
        "SUMMARY = {}",
        py(&abs(&layout.dir.join("summary.parquet"))?)
    );
    let _ = writeln!(s, "THREADS = {}", sweep.threads_per_run);
    s.push_str("CELL_NAMES = [\n");
    for p in cells {
        let _ = writeln!(s, "    {},", py(&p.cell.name));
    }
    s.push_str("]\n\n");
    s.push_str(
        r#"wildcard_constraints:
    cell="[^/]+",

localrules: all, summary


rule all:
    input:
        SUMMARY,


rule cell:
    input:
        CELLS + "/{cell}.yaml",
    output:
        RUNS + "/{cell}/run.h5",
    threads: THREADS
    params:
        dempipe=config["dempipe"],
        runs=RUNS,
    shell:
        "{params.dempipe:q} run {input:q} --out {params.runs:q} --threads {threads} --quiet"


rule summary:
    input:
        expand(RUNS + "/{cell}/run.h5", cell=CELL_NAMES),
    output:
        SUMMARY,
    params:
        dempipe=config["dempipe"],
        sweep=SWEEP,
        out=OUT,
    shell:
        "{params.dempipe:q} --quiet --out {params.out:q} sweep {params.sweep:q} --summarize"
"#,
    );
    Ok(s)
}

/// Write `DIR/Snakefile`.
pub fn emit(
    sweep: &Sweep,
    layout: &Layout,
    out: &Path,
    cells: &[Prepared],
    exe: &Path,
    dir: &Path,
) -> Result<std::path::PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let path = dir.join("Snakefile");
    let text = snakefile(sweep, layout, out, cells, exe)?;
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}
