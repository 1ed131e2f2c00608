//! Standard output that a closed pipe ends quietly (`kinecorr graph FILE | head`), as Unix
//! tools do, instead of the panic of `println!`.

use std::io::Write;

use anyhow::Result;

/// Writes `text` to standard output; a reader that went away is not an error.
pub fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.map_err(|e| anyhow::anyhow!("writing to standard output: {e}")),
    }
}
