//! Writing to the terminal: standard output that ends quietly when its
//! reader goes away, and the list of plots drawn.

use std::path::PathBuf;

use anyhow::Result;

pub(crate) fn emit(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(anyhow::Error::from(e).context("cannot write to standard output")),
    }
}

pub(crate) fn report_plots(r: Result<Vec<PathBuf>>) {
    match r {
        Ok(files) => {
            for f in files {
                eprintln!("plot: {}", f.display());
            }
        }
        Err(e) => eprintln!("drillsweep: warning: plots not drawn: {e:#}"),
    }
}

/// Writes the folder's `report.html` beside its pictures (a warning, not a
/// failure, if it cannot: the tables are what the run made).
pub(crate) fn report_page(dir: &std::path::Path) {
    match crate::output::report::write(dir) {
        Ok(f) => eprintln!("report: {}", f.display()),
        Err(e) => eprintln!("drillsweep: warning: report.html not written: {e:#}"),
    }
}
