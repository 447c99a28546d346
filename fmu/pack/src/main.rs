//! `fmu-pack`: writes `modelDescription/<id>.xml` from the variable tables and packages
//! `dist/<id>.fmu` (modelDescription.xml, binaries/linux64/<id>.so, documentation/index.html)
//! from release cdylibs built beforehand (`scripts/build_fmus.sh` does both).

use anyhow::{bail, Context, Result};
use clap::Parser;
use std::io::Write;
use std::path::PathBuf;
use zip::write::SimpleFileOptions;

/// Generate modelDescription.xml files and package the FMUs.
#[derive(Parser, Debug)]
#[command(version)]
struct Cli {
    /// Directory with the built cdylibs (lib*.so).
    #[arg(long, default_value = "target/release")]
    lib_dir: PathBuf,
    /// Where the checked-in modelDescription.xml files live.
    #[arg(long, default_value = "modelDescription")]
    xml_dir: PathBuf,
    /// Output directory for the .fmu files.
    #[arg(long, default_value = "dist")]
    out: PathBuf,
    /// Only check that the checked-in XML files match the code; write nothing.
    #[arg(long)]
    check: bool,
    /// Package the benchmark baseline (NullController) into OUT instead. No XML is written:
    /// the tracked `modelDescription/NullController.xml` is only compared by `--check`.
    #[arg(long)]
    bench: bool,
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let mut drift: Vec<String> = Vec::new();
    if cli.check {
        for f in fmu::FMUS.iter().chain(&fmu::BENCH_FMUS) {
            let xml_path = cli.xml_dir.join(format!("{}.xml", f.identifier));
            let on_disk = std::fs::read_to_string(&xml_path).unwrap_or_default();
            if on_disk != (f.model_description)() {
                drift.push(xml_path.display().to_string());
            }
        }
        if !drift.is_empty() {
            bail!("modelDescription files differ from the code: {} (run scripts/build_fmus.sh and commit them)", drift.join(", "));
        }
        return Ok(());
    }
    if !cli.bench {
        // the tracked descriptions of the benchmark FMUs too (only their packages are --bench's)
        for f in &fmu::BENCH_FMUS {
            let xml = (f.model_description)();
            let xml_path = cli.xml_dir.join(format!("{}.xml", f.identifier));
            if std::fs::read_to_string(&xml_path).ok().as_deref() != Some(xml.as_str()) {
                std::fs::create_dir_all(&cli.xml_dir)
                    .with_context(|| format!("cannot create {}", cli.xml_dir.display()))?;
                std::fs::write(&xml_path, &xml)
                    .with_context(|| format!("cannot write {}", xml_path.display()))?;
            }
        }
    }
    let list: &[fmu::FmuInfo] = if cli.bench {
        &fmu::BENCH_FMUS
    } else {
        &fmu::FMUS
    };
    for f in list {
        let xml = (f.model_description)();
        if !cli.bench {
            let xml_path = cli.xml_dir.join(format!("{}.xml", f.identifier));
            std::fs::create_dir_all(&cli.xml_dir)
                .with_context(|| format!("cannot create {}", cli.xml_dir.display()))?;
            // rewritten only when it differs, so an up-to-date checkout is left untouched
            if std::fs::read_to_string(&xml_path).ok().as_deref() != Some(xml.as_str()) {
                std::fs::write(&xml_path, &xml)
                    .with_context(|| format!("cannot write {}", xml_path.display()))?;
            }
        }
        let lib = cli.lib_dir.join(f.library);
        let binary = std::fs::read(&lib).with_context(|| {
            format!(
                "cannot read {}: build it first with `cargo build --release -p {}`",
                lib.display(),
                f.package
            )
        })?;
        std::fs::create_dir_all(&cli.out)
            .with_context(|| format!("cannot create {}", cli.out.display()))?;
        let fmu_path = cli.out.join(format!("{}.fmu", f.identifier));
        let file = std::fs::File::create(&fmu_path)
            .with_context(|| format!("cannot write {}", fmu_path.display()))?;
        let mut z = zip::ZipWriter::new(file);
        let opts =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        z.start_file("modelDescription.xml", opts)?;
        z.write_all(xml.as_bytes())?;
        z.start_file(
            format!("binaries/linux64/{}.so", f.identifier),
            opts.unix_permissions(0o755),
        )?;
        z.write_all(&binary)?;
        z.start_file("documentation/index.html", opts)?;
        z.write_all((f.documentation)().as_bytes())?;
        z.finish()?;
        println!("{}", fmu_path.display());
    }
    Ok(())
}
