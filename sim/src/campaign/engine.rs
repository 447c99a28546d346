//! The native engine: the out directory, resume, the plan, running a campaign.

use super::*;
use crate::error::{refuse, Context, Result, SimError};
use controller::params::Params;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// Writes `bytes` to `path` atomically (a temporary file in the same directory, renamed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp{}", std::process::id()));
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
}

/// The out directory's advisory lock (`OUT/.lock`, `flock`), held while a campaign writes
/// there; the Dask engine takes the same one. A second campaign on the directory is refused.
pub fn lock_out_dir(dir: &Path) -> Result<std::fs::File> {
    let path = dir.join(".lock");
    let f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    // the lock goes with the descriptor when `f` is dropped
    match rustix::fs::flock(&f, rustix::fs::FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(f),
        Err(e) if e == rustix::io::Errno::WOULDBLOCK => refuse!(
            "{} is in use by another campaign (it holds {}): wait for it to end, or choose another --out",
            dir.display(),
            path.display()
        ),
        Err(e) => Err(SimError::file(
            format!("cannot lock {}", path.display()),
            std::io::Error::from(e),
        )),
    }
}

/// Runs the run ids `ids` of `spec` (in parallel on `threads`, 0: every core) and returns
/// their results rows in run-id order, writing nothing: a shard of a campaign, as the Dask
/// engine's `--engine native` runs it on a worker. The rows are those [`run_campaign`]
/// writes for the same ids.
pub fn run_rows(
    spec: &Spec,
    ids: std::ops::Range<u64>,
    threads: usize,
) -> Result<Vec<Vec<String>>> {
    use rayon::prelude::*;
    let total = spec.total_runs();
    if ids.start >= ids.end || ids.end > total {
        refuse!(
            "--runs {}..{}: must be a non-empty range within the campaign's 0..{total}",
            ids.start,
            ids.end
        );
    }
    let base = spec.base(&Params::PAPER)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    Ok(pool.install(|| {
        let ids: Vec<u64> = ids.collect();
        ids.par_iter()
            .with_max_len(1)
            .map(|id| {
                let plan = spec.resolve(&base, *id);
                result_row(spec, &plan, &base.run(&plan))
            })
            .collect()
    }))
}

/// Options of [`run_campaign`].
#[derive(Clone, Debug)]
pub struct EngineOptions {
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Stop after this many new runs (a campaign stopped this way resumes like any other).
    pub max_runs: Option<u64>,
    /// Show a progress bar.
    pub progress: bool,
}

/// What [`run_campaign`] did.
#[derive(Clone, Debug)]
pub struct EngineReport {
    /// Runs found done in `results.csv` before starting.
    pub resumed: u64,
    /// Runs completed now.
    pub completed: u64,
    /// Runs of the campaign.
    pub total: u64,
    /// Whether the stop flag (Ctrl-C) ended the campaign early.
    pub interrupted: bool,
}

/// Cuts a last record that lacks its newline (the process killed while writing it: even
/// with every field there, its last number may be cut short, and the next row written would
/// be glued onto it): the file is truncated after its last newline. Returns whether it was.
fn drop_unterminated_tail(path: &Path) -> Result<bool> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    let len = f
        .metadata()
        .with_context(|| format!("cannot read {}", path.display()))?
        .len();
    // a record is a few kB: the last newline is within the last 1 MiB unless the file is
    // not one this engine wrote
    let tail = len.min(1 << 20);
    let mut buf = vec![0u8; tail as usize];
    f.seek(SeekFrom::Start(len - tail))
        .and_then(|_| f.read_exact(&mut buf))
        .with_context(|| format!("cannot read {}", path.display()))?;
    if buf.last().is_none_or(|b| *b == b'\n') {
        return Ok(false);
    }
    let Some(nl) = buf.iter().rposition(|b| *b == b'\n') else {
        refuse!(
            "{}: no complete line in its last MiB: not a file this engine wrote",
            path.display()
        );
    };
    let end = len - tail + nl as u64 + 1;
    f.set_len(end)
        .with_context(|| format!("cannot truncate {}", path.display()))?;
    eprintln!(
        "{}: dropped a last record without its newline at byte {end}",
        path.display()
    );
    Ok(true)
}

/// Reads `results.csv` record by record, calling `on_row` on each well-formed one, and
/// returns the header. A last record cut short (the process killed while writing it, also
/// one that lacks only its newline) is removed from the file; any other malformed record is
/// an error.
pub fn scan_results(
    path: &Path,
    mut on_row: impl FnMut(&csv::StringRecord),
) -> Result<Vec<String>> {
    let unterminated = drop_unterminated_tail(path)?;
    let mut rd = csv::ReaderBuilder::new()
        .flexible(true)
        .has_headers(true)
        .from_path(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let header: Vec<String> = rd
        .headers()
        .with_context(|| format!("{}: no header", path.display()))?
        .iter()
        .map(String::from)
        .collect();
    let mut good_end = rd.position().byte();
    let mut rec = csv::StringRecord::new();
    let mut cut = None;
    loop {
        match rd.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) if rec.len() == header.len() && rec[0].parse::<u64>().is_ok() => {
                if cut.is_some() {
                    refuse!(
                        "{}: a malformed record before byte {}: not a file this engine wrote",
                        path.display(),
                        rd.position().byte()
                    );
                }
                on_row(&rec);
                good_end = rd.position().byte();
            }
            _ => {
                if cut.is_some() || unterminated {
                    refuse!("{}: more than one malformed record", path.display());
                }
                cut = Some(good_end);
            }
        }
    }
    if let Some(end) = cut {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        f.set_len(end)
            .with_context(|| format!("cannot truncate {}", path.display()))?;
        eprintln!(
            "{}: dropped a last record cut short at byte {end}",
            path.display()
        );
    }
    Ok(header)
}

/// Reads `results.csv` as (header, rows) (see [`scan_results`]).
pub fn read_results(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let mut rows = Vec::new();
    let header = scan_results(path, |r| rows.push(r.iter().map(String::from).collect()))?;
    Ok((header, rows))
}

/// Writes the plan of `spec` to `dir/plan.csv` and `dir/plan.json` (atomically): one row per
/// run with its resolved parameters, and what an engine needs besides (scenario, duration,
/// control period, the results header).
pub fn write_plan(spec: &Spec, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let base = spec.base(&Params::PAPER)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    let plan_csv = "cannot write the plan (plan.csv)";
    w.write_record(plan_header()).context(plan_csv)?;
    for id in 0..spec.total_runs() {
        w.write_record(plan_row(&spec.resolve(&base, id)))
            .context(plan_csv)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| SimError::file(plan_csv, e.into_error()))?;
    write_atomic(&dir.join("plan.csv"), &bytes)?;
    let meta = serde_json::json!({
        "scenario": spec.scenario,
        "duration": base.scenario.duration,
        "control_period": base.nominal.control_period(),
        "h_max": base.scenario.h_max,
        "direct_wrench": base.scenario.direct_wrench,
        "profile": if spec.realistic { "realistic" } else { "paper" },
        "controller_model": spec.controller_model,
        "success_threshold": spec.success_threshold,
        "nominal": {"m": base.nominal.m, "J": base.nominal.inertia, "l_m": base.nominal.l_m,
                    "l_p": base.nominal.l_p},
        "metrics": spec.metrics,
        "results_header": results_header(spec),
        "spec_sha256": spec.sha256,
        "total_runs": spec.total_runs(),
    });
    let mut meta = meta;
    if spec.realistic {
        // what the FMU loop needs besides the plan rows to run the realistic loop
        let est = crate::RealisticSetup::new(0).estimator;
        let period = base.nominal.control_period();
        let n_imu = crate::realistic::imu_samples_per_tick(period);
        meta["realistic"] = serde_json::json!({
            "unit_seed_base": base.unit_seed_base(),
            "imu_samples_per_tick": n_imu,
            "ground_limit": crate::realistic::ground_limit(&est),
            "estimator": {
                "acc_cutoff_hz": est.acc_cutoff_hz.unwrap_or(0.0),
                "gyro_cutoff_hz": est.gyro_cutoff_hz.unwrap_or(0.0),
                "mag_cutoff_hz": est.mag_cutoff_hz.unwrap_or(0.0),
                "vertical_omega": est.vertical_omega,
                "calibration.duration_s": est.calibration.duration_s,
            },
        });
    }
    write_atomic(
        &dir.join("plan.json"),
        serde_json::to_string_pretty(&meta)
            .context("cannot write plan.json")?
            .as_bytes(),
    )
}

/// Runs a campaign into `dir`: `results.csv` streamed row by row (resumable: run ids already
/// there are skipped; rows of another spec, told by their `spec_sha256`, are refused),
/// `spec.toml` (a rerun with another spec is refused) and `summary.json`
/// (atomic). `stop` (set by Ctrl-C) lets in-flight runs finish and starts no new one.
pub fn run_campaign(
    spec: &Spec,
    spec_text: &str,
    dir: &Path,
    opts: &EngineOptions,
    stop: &AtomicBool,
) -> Result<EngineReport> {
    use rayon::prelude::*;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // held until this function returns
    let _lock = lock_out_dir(dir)?;
    let spec_path = dir.join("spec.toml");
    let results = dir.join("results.csv");
    let copied = match std::fs::read_to_string(&spec_path) {
        Ok(old) if old != spec_text => refuse!(
            "{} holds a campaign of another spec ({} differs): choose another --out, or remove the directory (its results belong to the old spec)",
            dir.display(),
            spec_path.display()
        ),
        Ok(_) => true,
        Err(_) => false,
    };
    let header = results_header(spec);
    let total = spec.total_runs();
    let mut done = vec![false; total as usize];
    let mut resumed = 0;
    if results.exists() {
        let mut outside = None;
        let mut foreign = None;
        let h = scan_results(&results, |r| {
            if r.get(r.len() - 1) != Some(spec.sha256.as_str()) {
                foreign.get_or_insert_with(|| (r[0].to_string(), r[r.len() - 1].to_string()));
            }
            let id: u64 = r[0].parse().expect("checked by scan_results");
            match done.get_mut(id as usize) {
                Some(d) => {
                    resumed += u64::from(!*d);
                    *d = true;
                }
                None => outside = Some(id),
            }
        })?;
        if h != header {
            refuse!(
                "{}: its columns differ from this spec's results: choose another --out",
                results.display()
            );
        }
        if let Some((id, hash)) = foreign {
            refuse!(
                "{}: run {id} was written by the spec with sha256 {hash}..., not this one ({}...): choose another --out, or remove the directory",
                results.display(),
                spec.sha256
            );
        }
        if let Some(id) = outside {
            refuse!("{}: run id {id} is not in this campaign", results.display());
        }
    }
    if !copied {
        // every row there (if any) is this spec's: the copy was lost, not the spec changed
        write_atomic(&spec_path, spec_text.as_bytes())?;
    }
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&results)
        .with_context(|| format!("cannot open {}", results.display()))?;
    let fresh = file
        .metadata()
        .with_context(|| format!("cannot read {}", results.display()))?
        .len()
        == 0;
    let mut w = csv::Writer::from_writer(file);
    if fresh {
        let what = || format!("cannot write {}", results.display());
        w.write_record(&header).with_context(what)?;
        w.flush().with_context(what)?;
    }
    let writer = Mutex::new(w);
    let mut pending: Vec<u64> = (0..total).filter(|i| !done[*i as usize]).collect();
    if let Some(m) = opts.max_runs {
        pending.truncate(m.min(MAX_RUNS) as usize);
    }
    let bar = if opts.progress {
        indicatif::ProgressBar::new(total)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs ({per_sec}, ETA {eta}) {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(spec.scenario.clone());
    bar.set_position(resumed);
    let base = spec.base(&Params::PAPER)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .context("thread pool")?;
    let completed = AtomicU64::new(0);
    let write_err: Mutex<Option<SimError>> = Mutex::new(None);
    pool.install(|| {
        pending.par_iter().with_max_len(1).for_each(|id| {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            let plan = spec.resolve(&base, *id);
            let outcome = base.run(&plan);
            let row = result_row(spec, &plan, &outcome);
            let mut w = writer.lock().unwrap_or_else(|e| e.into_inner());
            if let Err(e) = w
                .write_record(&row)
                .and_then(|_| w.flush().map_err(Into::into))
            {
                stop.store(true, Ordering::Relaxed);
                write_err
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(SimError::file(
                        format!("cannot append to {}", results.display()),
                        e,
                    ));
                return;
            }
            drop(w);
            completed.fetch_add(1, Ordering::Relaxed);
            bar.inc(1);
        })
    });
    bar.finish_and_clear();
    drop(writer);
    if let Some(e) = write_err.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let summary = summarise_file(spec, &results)?;
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)
            .context("cannot write summary.json")?
            .as_bytes(),
    )?;
    let completed = completed.into_inner();
    Ok(EngineReport {
        resumed,
        completed,
        total,
        interrupted: stop.load(Ordering::Relaxed) && resumed + completed < total,
    })
}
