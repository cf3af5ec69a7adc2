//! `motion-cli convert`: the poses of any input in another pose format, exact and
//! without fitting (docs/math.md §15 for bags).

use std::io::IsTerminal;
use std::path::Path;

use motion_core::InputFormat;
use motion_io::{McapOptions, write_mcap, write_poses};

use crate::cli::ConvertArgs;
use crate::input::Input;
use crate::output::write_to;

/// The format an output file's extension names, if any.
fn from_extension(path: &Path) -> Option<InputFormat> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    Some(match ext.as_str() {
        "tum" => InputFormat::Tum,
        "csv" => InputFormat::Euroc,
        "json" => InputFormat::Json,
        "mcap" => InputFormat::Mcap,
        _ => return None,
    })
}

pub fn run(args: &ConvertArgs) -> anyhow::Result<()> {
    let format = args
        .format
        .or_else(|| args.output.as_deref().and_then(from_extension))
        .unwrap_or(InputFormat::Tum);
    let to_stdout = args.output.as_deref().is_none_or(|p| p.as_os_str() == "-");
    if format == InputFormat::Mcap && to_stdout && std::io::stdout().is_terminal() {
        anyhow::bail!("--format mcap is binary: give -o FILE or redirect standard output");
    }
    let input = Input::read(&args.input)?;
    let t = &input.trajectory;
    let timestamps = t.timestamps.as_ref();
    write_to(args.output.as_deref(), input.path(), |w| {
        match format {
            InputFormat::Mcap => {
                let options = McapOptions {
                    topic: args.output_topic.clone(),
                    frame_id: args.frame_id.clone(),
                };
                write_mcap(&t.poses, timestamps, &options, w)
            }
            _ => write_poses(&t.poses, timestamps, format, w),
        }
        .map_err(|e| input.error(e))?;
        w.flush()?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(
            from_extension(Path::new("a/gt.MCAP")),
            Some(InputFormat::Mcap)
        );
        assert_eq!(
            from_extension(Path::new("gt.csv")),
            Some(InputFormat::Euroc)
        );
        assert_eq!(from_extension(Path::new("gt.tum")), Some(InputFormat::Tum));
        assert_eq!(from_extension(Path::new("gt.txt")), None);
    }
}
