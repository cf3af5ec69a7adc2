//! `motion-cli info`: what a file holds, to check it before fitting.

use std::fmt::Write as _;
use std::io::Write;

use anyhow::{Context, anyhow};
use motion_core::InputFormat;
use motion_io::{TfLink, Topic, db3_topics, mcap_topics, path_bag, path_tf_links, ros1_topics};

use motion_core::design::{chord_lengths, max_degree};
use motion_core::gaps::{Gaps, MaxGap, seconds_text};
use motion_core::space::{alignment_flips, auto_radius, check_radius};
use motion_io::{Time, Timestamps, Trajectory};

use crate::cli::InfoArgs;
use crate::input::{Input, locate};

/// Steps listed one by one up to this many poses.
const LIST_STEPS: usize = 20;

/// The format and topics of a bag (an MCAP, `.db3` or ROS 1 file, or a ROS 2 bag
/// directory), `None` for any other input (standard input included).
fn bag_topics(args: &InfoArgs) -> anyhow::Result<Option<(InputFormat, Vec<Topic>)>> {
    let file = &args.input.file;
    let forced = args.input.format.input_format;
    let name = file.display().to_string();
    let located = |e| anyhow!(locate(&e, &name, None));
    if file.join("metadata.yaml").is_file() {
        return path_bag(file).map_err(located);
    }
    if file.as_os_str() == "-" || !file.is_file() {
        return Ok(None);
    }
    match forced {
        // a look at the magic only: text files are read once, as poses
        None => path_bag(file).map_err(located),
        Some(InputFormat::Mcap) => {
            let bytes = std::fs::read(file).with_context(|| format!("cannot read {name}"))?;
            mcap_topics(&bytes)
                .map(|t| Some((InputFormat::Mcap, t)))
                .map_err(located)
        }
        Some(f @ InputFormat::Rosbag2) => db3_topics(file).map(|t| Some((f, t))).map_err(located),
        Some(f @ InputFormat::Rosbag1) => ros1_topics(file).map(|t| Some((f, t))).map_err(located),
        Some(_) => Ok(None),
    }
}

/// The links of a bag's `/tf` and `/tf_static` (none when it has neither topic).
fn bag_links(args: &InfoArgs, topics: &[Topic]) -> anyhow::Result<Vec<TfLink>> {
    if !topics
        .iter()
        .any(|t| t.name == motion_io::bag::TF_TOPIC || t.name == motion_io::bag::TF_STATIC_TOPIC)
    {
        return Ok(Vec::new());
    }
    let name = args.input.file.display().to_string();
    let links = path_tf_links(&args.input.file).map_err(|e| anyhow!(locate(&e, &name, None)))?;
    Ok(links.unwrap_or_default())
}

/// The block of a bag's `/tf` links, nothing without them.
fn write_links(s: &mut String, links: &[TfLink]) -> std::fmt::Result {
    if links.is_empty() {
        return Ok(());
    }
    writeln!(s, "tf links      {} (/tf and /tf_static)", links.len())?;
    let names: Vec<String> = links
        .iter()
        .map(|l| format!("{} -> {}", l.parent, l.child))
        .collect();
    let width = names.iter().map(|n| n.len()).max().unwrap_or(0);
    for (l, name) in links.iter().zip(&names) {
        writeln!(
            s,
            "  {name:<width$}  {:<7}  {:>8} transform{}",
            if l.is_static { "static" } else { "dynamic" },
            l.transforms,
            if l.transforms == 1 { "" } else { "s" }
        )?;
    }
    Ok(())
}

/// The table of a bag's topics.
fn write_topics(
    s: &mut String,
    name: &str,
    format: InputFormat,
    topics: &[Topic],
) -> std::fmt::Result {
    writeln!(s, "file          {name}")?;
    writeln!(s, "format        {format}")?;
    writeln!(s, "topics        {}", topics.len())?;
    let width = topics.iter().map(|t| t.name.len()).max().unwrap_or(0);
    let type_width = topics
        .iter()
        .map(|t| t.message_type.len())
        .max()
        .unwrap_or(0);
    for t in topics {
        writeln!(
            s,
            "  {:<width$}  {:<type_width$}  {:>8} message{}{}",
            t.name,
            t.message_type,
            t.messages,
            if t.messages == 1 { " " } else { "s" },
            if t.poses.is_some() { "  poses" } else { "" }
        )?;
    }
    Ok(())
}

pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let mut s = String::new();
    let mut topic = args.input.topic.clone();
    if let Some((format, topics)) = bag_topics(args)? {
        let name = args.input.file.display().to_string();
        write_topics(&mut s, &name, format, &topics)?;
        let links = bag_links(args, &topics)?;
        write_links(&mut s, &links)?;
        let candidates = topics.iter().filter(|t| t.poses.is_some()).count();
        let chosen = args.input.topic.is_some() || args.input.tf.is_some();
        if !chosen && candidates != 1 {
            writeln!(
                s,
                "{}{}",
                if candidates == 0 {
                    "no topic carries poses"
                } else {
                    "choose a topic of poses with --topic to describe its trajectory"
                },
                match (links.is_empty(), candidates) {
                    (true, _) => "",
                    (false, 0) => ": describe a chain of the tf links with --tf PARENT:CHILD",
                    (false, _) => ", or a chain of the tf links with --tf PARENT:CHILD",
                }
            )?;
            return print(&s);
        }
        if topic.is_none() && args.input.tf.is_none() {
            topic = topics
                .iter()
                .find(|t| t.poses.is_some())
                .map(|t| t.name.clone());
        }
        writeln!(s)?;
    }
    let input = Input::read(&args.input)?;
    let t = &input.trajectory;
    let poses = &t.poses;
    let count = poses.len();
    let lines = match (t.line_of(0), t.line_of(count - 1)) {
        (Some(a), Some(b)) => format!(" (lines {a} to {b})"),
        _ => String::new(),
    };
    writeln!(s, "file          {}", input.name)?;
    writeln!(s, "format        {}", t.format)?;
    if let Some(topic) = &topic {
        writeln!(s, "topic         {topic}")?;
    }
    if let Some(chain) = &args.input.tf {
        writeln!(s, "tf chain      {} -> {}", chain.parent, chain.child)?;
    }
    writeln!(s, "poses         {count}{lines}")?;
    match &t.timestamps {
        Some(tau) if count > 1 => {
            let times: Vec<Time> = tau.iter().collect();
            // steps from exact differences (integers for nanoseconds)
            let steps: Vec<f64> = times.windows(2).map(|w| w[1].seconds_since(w[0])).collect();
            let (lo, hi) = min_max(&steps);
            writeln!(
                s,
                "timestamps    {} to {} {} ({} s), steps {} s to {} s{}",
                tau.text(0),
                tau.text(count - 1),
                tau.unit(),
                tau.seconds_since_first(count - 1),
                lo,
                hi,
                if lo > 0.0 {
                    ""
                } else if lo == 0.0 {
                    " (repeated: interpolation with --params time will fail, approximation is fine)"
                } else {
                    " (decreasing: --params time will fail)"
                }
            )?;
            writeln!(s, "gaps          {}", gaps_line(tau, t))?;
        }
        Some(tau) => writeln!(s, "timestamps    {} {}", tau.text(0), tau.unit())?,
        None => writeln!(s, "timestamps    none")?,
    }
    let axis = |i: usize| min_max(&poses.iter().map(|p| p.translation()[i]).collect::<Vec<_>>());
    let (x, y, z) = (axis(0), axis(1), axis(2));
    writeln!(
        s,
        "translation   x {} to {}, y {} to {}, z {} to {}",
        x.0, x.1, y.0, y.1, z.0, z.1
    )?;
    let automatic = auto_radius(poses);
    let radius = match args.radius {
        Some(r) => check_radius(r).map_err(|e| anyhow::anyhow!(locate(&e, &input.name, None)))?,
        None => automatic,
    };
    let largest = poses
        .iter()
        .map(|p| p.translation().amax())
        .fold(0.0, f64::max);
    writeln!(
        s,
        "radius        {automatic} (automatic: 24 L / pi, L = {largest}){}",
        match args.radius {
            Some(r) => format!("; chord lengths below use R = {r}"),
            None => String::new(),
        }
    )?;
    if count > 1 {
        let chords = chord_lengths(poses, radius);
        let (lo, hi) = min_max(&chords);
        let total: f64 = chords.iter().sum();
        let repeated = chords.iter().filter(|d| **d == 0.0).count();
        writeln!(
            s,
            "chord lengths total {total}, min {lo}, max {hi}, mean {}{}",
            total / chords.len() as f64,
            if repeated > 0 {
                format!("; {repeated} repeated poses (chord interpolation will fail)")
            } else {
                String::new()
            }
        )?;
        if count <= LIST_STEPS {
            for (k, d) in chords.iter().enumerate() {
                let (a, b) = (&poses[k], &poses[k + 1]);
                writeln!(
                    s,
                    "  {k:>3} -> {:<3} translation {:<12.6} rotation {:<10.4} deg  chord {d:.6}",
                    k + 1,
                    (b.translation() - a.translation()).norm(),
                    a.angle_to(b).to_degrees()
                )?;
            }
        }
    }
    let flips = alignment_flips(poses).iter().filter(|f| **f).count();
    writeln!(
        s,
        "alignment     {flips} quaternion sign{} would flip",
        if flips == 1 { "" } else { "s" }
    )?;
    match t.renormalised {
        Some(r) => writeln!(
            s,
            "unit norm     {} quaternions renormalised, furthest from 1: {}",
            r.count, r.worst_norm
        )?,
        None => writeln!(s, "unit norm     all quaternions unit to 1e-6")?,
    }
    writeln!(s, "max degree    {}", max_degree(count))?;
    print(&s)
}

fn print(s: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(s.as_bytes())?;
    out.flush()?;
    Ok(())
}

fn min_max(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        })
}

/// The gaps of the timestamps under the default rule (docs/math.md §8): what `--at`
/// and `--rate` will refuse to sample in.
fn gaps_line(times: &Timestamps, t: &Trajectory) -> String {
    let gaps = Gaps::of(times, MaxGap::MedianSteps);
    let Some(longest) = gaps.longest() else {
        return format!("none longer than {}", gaps.limit_phrase());
    };
    let place = match (t.line_of(longest.pose), t.line_of(longest.pose + 1)) {
        (Some(a), Some(b)) => format!("lines {a} and {b}"),
        _ => format!("poses {} and {}", longest.pose, longest.pose + 1),
    };
    format!(
        "{} longer than {}: longest {} s between {place} (--at and --rate refuse times in them; see --max-gap)",
        gaps.gaps().len(),
        gaps.limit_phrase(),
        seconds_text(longest.seconds),
    )
}
