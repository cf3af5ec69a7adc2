//! Text pose formats, parsed in blocks of whole lines, each block split across the
//! cores.

use std::io::Read;

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use crate::decimal::{parse_decimal, parse_fast, parse_integer};
use crate::{InputFormat, Renormalised, TimeProblem, TimeUnit, Timestamps, Trajectory, json};
use motion_core::ParseProblem;
use motion_core::time::{TimestampsBuilder, parse_nanoseconds};
use motion_core::{MotionError, Pose, ROTATION_TOLERANCE};

/// Bytes read per block.
const BLOCK: usize = 8 << 20;
/// Lines longer than this are not pose lines.
const MAX_LINE: usize = 1 << 20;
/// Bytes per parallel piece of a block, at least.
const PIECE: usize = 256 << 10;
/// The fourth value of a seed translation row must be zero to within this.
const TRANSLATION_W_TOLERANCE: f64 = 1e-12;

/// Parses poses from bytes in memory; `format` forces a format, else it is detected
/// from the content, never a file name: MCAP, `.db3` (SQLite) and ROS 1 bags by their
/// magic bytes (their only topic of poses; [`read_mcap`](crate::read_mcap) chooses
/// one), JSON by a leading `{`, EuRoC by its
/// `#timestamp,...` header or by comma-separated lines that start with an integer
/// nanosecond stamp, the other text formats by the first line's width.
///
/// ```
/// use motion_io::{parse_poses, InputFormat, Time};
/// let tum = b"# time x y z qx qy qz qw\n0.0 1 2 3 0 0 0 1\n0.5 1 2 4 0 0 0 1\n";
/// let read = parse_poses(tum, None).unwrap();
/// assert_eq!(read.format, InputFormat::Tum);
/// assert_eq!(read.timestamps.as_ref().unwrap().get(1), Some(Time::Seconds(0.5)));
/// assert_eq!(read.line_of(1), Some(3));
///
/// let euroc = b"#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n\
///     1403636579758555392, 4.688, -1.786, 0.783, 0.534, -0.153, -0.827, -0.082\n";
/// let read = parse_poses(euroc, None).unwrap();
/// assert_eq!(read.format, InputFormat::Euroc);
/// assert_eq!(read.timestamps.as_ref().unwrap().text(0), "1403636579758555392");
///
/// let err = parse_poses(b"0 0 0 1\n0 0 x 1\n", None).unwrap_err();
/// assert_eq!(err.to_string(), "line 2, column 5: expected a number, found `x`");
/// ```
///
/// # Errors
/// As [`read_poses`].
pub fn parse_poses(bytes: &[u8], format: Option<InputFormat>) -> Result<Trajectory, MotionError> {
    if let Some(bag) = wants_bag(format, bytes) {
        return crate::bag::read_bytes(bytes, bag, &ReadOptions::new());
    }
    if wants_json(format, bytes) {
        check_no_nul(bytes, 0)?;
        return json::parse(bytes);
    }
    // one block: the text is in memory already
    let mut parser = Parser::new(format);
    parser.feed(bytes)?;
    parser.finish()
}

/// Reads poses from a stream, block by block: memory holds the poses and two blocks,
/// never the whole text (JSON excepted); the next block is read while the cores parse
/// the last. Formats are detected as by [`parse_poses`].
///
/// # Errors
/// [`MotionError::Parse`] at the line and column of the first bad value or line,
/// [`MotionError::Empty`] when there are no poses, [`MotionError::Binary`] for input
/// that is not text, [`MotionError::Io`] when reading fails, [`MotionError::Bag`] for
/// a bag (MCAP, `.db3`, ROS 1) that cannot be read as poses (as
/// [`read_mcap`](crate::read_mcap); `.db3` and ROS 1 bags are read from a temporary
/// copy, as their readers read files).
pub fn read_poses<R: Read>(
    reader: R,
    format: Option<InputFormat>,
) -> Result<Trajectory, MotionError> {
    read_poses_with(reader, &ReadOptions::new().format(format))
}

/// How [`read_poses_with`] reads: the format (detected when `None`) and, for bags,
/// the topic (the only topic of poses when `None`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// The format, detected from the content when `None`.
    pub format: Option<InputFormat>,
    /// A bag's topic to read, its only topic of poses when `None`.
    pub topic: Option<String>,
    /// A bag's chain of `/tf` and `/tf_static` to read instead of a topic
    /// (docs/math.md §15).
    pub tf: Option<crate::TfChain>,
}

impl ReadOptions {
    /// Everything detected.
    pub fn new() -> Self {
        Self::default()
    }

    /// With the format forced (or detected, for `None`).
    pub fn format(mut self, format: Option<InputFormat>) -> Self {
        self.format = format;
        self
    }

    /// With a bag's topic chosen (or the only one, for `None`).
    pub fn topic(mut self, topic: Option<String>) -> Self {
        self.topic = topic;
        self
    }

    /// With a bag's chain of transforms chosen instead of a topic.
    pub fn tf(mut self, tf: Option<crate::TfChain>) -> Self {
        self.tf = tf;
        self
    }

    /// The chain of transforms to read, `None` for a topic.
    ///
    /// # Errors
    /// [`TfProblem::TopicAndChain`](motion_core::TfProblem::TopicAndChain) when a topic
    /// is chosen too.
    pub(crate) fn chain(&self) -> Result<Option<&crate::TfChain>, MotionError> {
        match (&self.topic, &self.tf) {
            (Some(topic), Some(chain)) => Err(MotionError::Bag(motion_core::BagProblem::from(
                motion_core::TfProblem::TopicAndChain {
                    topic: topic.clone(),
                    chain: chain.to_string(),
                },
            ))),
            (_, tf) => Ok(tf.as_ref()),
        }
    }
}

/// [`read_poses`] with a bag's topic: `options.topic` is the topic of a bag (MCAP,
/// `.db3`, ROS 1) to read ([`read_mcap`](crate::read_mcap)).
///
/// # Errors
/// As [`read_poses`]; [`BagProblem::TopicOfText`](motion_core::BagProblem::TopicOfText)
/// for a topic given with a text file.
pub fn read_poses_with<R: Read>(
    mut reader: R,
    options: &ReadOptions,
) -> Result<Trajectory, MotionError> {
    let format = options.format;
    let mut parser = Parser::new(format);
    let mut buf: Vec<u8> = Vec::new();
    // the block being read while `buf` is parsed; the two swap, so their pages are
    // touched once
    let mut next: Vec<u8> = Vec::new();
    let mut eof = read_block(&mut reader, &mut buf)?;
    if let Some(bag) = wants_bag(format, &buf) {
        // binary, read whole: its summary (or index) is at the end
        reader.read_to_end(&mut buf)?;
        return crate::bag::read_bytes(&buf, bag, options);
    }
    if let Some(chain) = &options.tf {
        return Err(MotionError::Bag(motion_core::BagProblem::from(
            motion_core::TfProblem::ChainOfText {
                chain: chain.to_string(),
            },
        )));
    }
    if let Some(topic) = &options.topic {
        return Err(MotionError::Bag(motion_core::BagProblem::TopicOfText {
            topic: topic.clone(),
        }));
    }
    if wants_json(format, &buf) {
        reader.read_to_end(&mut buf)?;
        check_no_nul(&buf, 0)?;
        return json::parse(&buf);
    }
    loop {
        if eof {
            parser.feed(&buf)?;
            return parser.finish();
        }
        match memchr::memrchr(b'\n', &buf) {
            Some(last) => {
                let (whole, tail) = buf.split_at(last + 1);
                next.clear();
                next.extend_from_slice(tail);
                let offset = parser.consumed;
                let mut fed = Ok(());
                let read = rayon::in_place_scope(|s| {
                    s.spawn(|_| fed = parser.feed(whole));
                    read_block(&mut reader, &mut next)
                });
                if let Err(e) = fed {
                    // a NUL in the unfinished line after them counts too
                    check_no_nul(&buf, offset)?;
                    return Err(e);
                }
                eof = read?;
                std::mem::swap(&mut buf, &mut next);
            }
            None if buf.len() > MAX_LINE => {
                check_no_nul(&buf, parser.consumed)?;
                return Err(parse_error(
                    parser.line + 1,
                    1,
                    ParseProblem::LineTooLong { limit: MAX_LINE },
                ));
            }
            None => eof = read_block(&mut reader, &mut buf)?,
        }
    }
}

/// Appends up to a block to `buf`; whether the input has ended. NUL bytes are found
/// by the parser ([`Parser::feed`]).
fn read_block<R: Read>(reader: &mut R, buf: &mut Vec<u8>) -> Result<bool, MotionError> {
    let n = reader.by_ref().take(BLOCK as u64).read_to_end(buf)?;
    Ok(n == 0)
}

/// Reads the times of a times file (what `--at` takes): the timestamps of any
/// timestamped pose file (TUM, EuRoC, JSON with times, an MCAP bag's only topic of
/// poses), converted exactly to `unit` (docs/math.md §8), or one time per line in `unit` with `#` comments and blank
/// lines. Each time keeps its text, so that outputs can carry it unchanged.
///
/// ```
/// use motion_io::{read_times, Time, TimeUnit};
/// let t = read_times(&b"# t\n1311868229.5760\n1311868229.6\n"[..], TimeUnit::Seconds).unwrap();
/// assert_eq!(t.text(0), "1311868229.5760");
/// let euroc = &b"#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n\
///     1403636579758555392,0,0,0,1,0,0,0\n"[..];
/// let t = read_times(euroc, TimeUnit::Seconds).unwrap();
/// assert_eq!(t.text(0), "1403636579.758555392");
/// let err = read_times(&b"1\n2 3\n"[..], TimeUnit::Seconds).unwrap_err();
/// assert_eq!(err.to_string(), "line 2, column 3: found 2 values on this line: a times file holds one time per line (or is a TUM or EuRoC pose file)");
/// ```
///
/// # Errors
/// [`MotionError::Parse`] at the line and column of a value that is not a time of
/// `unit` (not a number, NaN, a fraction of a nanosecond...) or of a line with more
/// than one value; [`MotionError::Empty`] when the file holds no times;
/// [`MotionError::UntimedPoses`] for a pose file without timestamps; what
/// [`read_poses`] returns for a bad pose file.
pub fn read_times<R: Read>(mut reader: R, unit: TimeUnit) -> Result<Timestamps, MotionError> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes)?;
    if let Some(bag) = crate::bag::sniff(&bytes) {
        // a bag's stamps, of its only topic of poses
        let poses = crate::bag::read_bytes(&bytes, bag, &ReadOptions::new())?;
        let times = poses.timestamps.ok_or(MotionError::UntimedPoses {
            format: poses.format,
        })?;
        return times.to_unit(unit);
    }
    check_no_nul(&bytes, 0)?;
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    let text = std::str::from_utf8(body).map_err(|e| MotionError::Binary {
        offset: bytes.len() - body.len() + e.valid_up_to(),
        byte: body[e.valid_up_to()],
    })?;
    let mut euroc_header = false;
    let mut first_row = None;
    let json = wants_json(None, body);
    for (line_no, line) in (1..).zip(text.split_inclusive('\n')).filter(|_| !json) {
        euroc_header |= is_euroc_header(line);
        if let Some(row) = parse_row(line, line_no)? {
            first_row = Some(row.width);
            break;
        }
    }
    if json || euroc_header || first_row.is_some_and(|w| w > 1) {
        let poses = parse_poses(&bytes, None)?;
        let Some(times) = &poses.timestamps else {
            return Err(MotionError::UntimedPoses {
                format: poses.format,
            });
        };
        return times.to_unit(unit).map_err(|e| match e {
            MotionError::InvalidTime { index, problem } => parse_error(
                poses.line_of(index).unwrap_or(1),
                1,
                ParseProblem::Time(problem),
            ),
            other => other,
        });
    }
    let mut times = TimestampsBuilder::new(unit);
    for (line_no, line) in (1..).zip(text.split_inclusive('\n')) {
        let Some(row) = parse_row(line, line_no)? else {
            continue;
        };
        if row.width > 1 {
            let column = char_column(line.as_bytes(), row.starts[1] as usize);
            return Err(parse_error(
                line_no,
                column,
                ParseProblem::OneTimePerLine { found: row.width },
            ));
        }
        let field = row.first_str(line);
        let pushed = match unit {
            TimeUnit::Seconds => {
                times.push_seconds(row.values[0], field);
                Ok(())
            }
            TimeUnit::Nanoseconds => times.push(field),
        };
        pushed.map_err(|problem| {
            parse_error(
                line_no,
                char_column(line.as_bytes(), row.starts[0] as usize),
                ParseProblem::Time(problem),
            )
        })?;
    }
    let times = times.finish();
    if times.is_empty() {
        return Err(MotionError::Empty {
            expected: "expected one time per line, or a TUM, EuRoC or JSON pose file with timestamps",
        });
    }
    Ok(times)
}

/// A bag format when forced, or when the input starts with a bag's magic bytes.
fn wants_bag(format: Option<InputFormat>, buf: &[u8]) -> Option<InputFormat> {
    match format {
        Some(f @ (InputFormat::Mcap | InputFormat::Rosbag2 | InputFormat::Rosbag1)) => Some(f),
        Some(_) => None,
        None => crate::bag::sniff(buf),
    }
}

/// JSON when forced, or when the first non-blank byte opens an object or array.
fn wants_json(format: Option<InputFormat>, buf: &[u8]) -> bool {
    match format {
        Some(f) => f == InputFormat::Json,
        None => match buf
            .iter()
            .find(|b| !b.is_ascii_whitespace() && **b != 0xEF && **b != 0xBB && **b != 0xBF)
        {
            Some(b) => *b == b'{' || *b == b'[',
            None => false,
        },
    }
}

fn check_no_nul(bytes: &[u8], offset: usize) -> Result<(), MotionError> {
    match memchr::memchr(0, bytes) {
        Some(i) => Err(MotionError::Binary {
            offset: offset + i,
            byte: 0,
        }),
        None => Ok(()),
    }
}

fn parse_error(line: usize, column: usize, problem: ParseProblem) -> MotionError {
    MotionError::Parse {
        line,
        column,
        problem,
    }
}

/// Values of one line, up to the widest format, with where each value starts.
struct Row {
    values: [f64; 12],
    /// Byte offsets in the line of the first 13 values.
    starts: [u32; 13],
    /// Byte offset in the line where the first value ends.
    first_end: u32,
    /// The first value as an integer, when it is one of at most 19 digits and the
    /// scan was asked for it (EuRoC's nanosecond stamps).
    stamp: Option<u64>,
    width: usize,
}

impl Row {
    fn new() -> Self {
        Self {
            values: [0.0; 12],
            starts: [0; 13],
            first_end: 0,
            stamp: None,
            width: 0,
        }
    }

    /// The text of the first value (a timestamp).
    fn first<'a>(&self, line: &'a [u8]) -> &'a [u8] {
        &line[self.starts[0] as usize..self.first_end as usize]
    }

    /// The text of the first value of a line that is text.
    fn first_str<'a>(&self, line: &'a str) -> &'a str {
        &line[self.starts[0] as usize..self.first_end as usize]
    }
}

/// A seed row kept until the file's end tells rotations from translations.
#[derive(Clone, Copy, Default)]
struct SeedRow {
    values: [f64; 4],
    line: u32,
    /// Column of the fourth value.
    w_column: u32,
}

/// The rows read so far, in the vectors the trajectory keeps: poses, their lines, and
/// times as values, texts back to back and text ends (the vectors of other formats
/// stay empty).
#[derive(Default)]
struct Output {
    poses: Vec<Pose>,
    lines: Vec<u32>,
    seconds: Vec<f64>,
    nanoseconds: Vec<i64>,
    text: String,
    ends: Vec<usize>,
    seed: Vec<SeedRow>,
    renormalised: Option<Renormalised>,
}

impl Output {
    /// Rows so far.
    fn rows(&self, format: InputFormat) -> usize {
        match format {
            InputFormat::Seed => self.seed.len(),
            _ => self.poses.len(),
        }
    }

    /// `count` more slots for rows of `format`, filled on all cores, for pieces parsed in
    /// parallel to write their rows in place (no copy of a piece's rows afterwards).
    fn grow(&mut self, format: InputFormat, count: usize) {
        fn fill<T: Clone + Send>(v: &mut Vec<T>, value: T, count: usize) {
            v.par_extend(rayon::iter::repeat_n(value, count));
        }
        if format == InputFormat::Seed {
            return fill(&mut self.seed, SeedRow::default(), count);
        }
        fill(&mut self.poses, Pose::identity(), count);
        fill(&mut self.lines, 0, count);
        match format.time_unit() {
            Some(TimeUnit::Seconds) => fill(&mut self.seconds, 0.0, count),
            Some(TimeUnit::Nanoseconds) => fill(&mut self.nanoseconds, 0, count),
            None => return,
        }
        fill(&mut self.ends, 0, count);
    }

    /// The slots from row `from` on.
    fn slots_from(&mut self, from: usize) -> Slots<'_> {
        fn tail<T>(v: &mut [T], from: usize) -> &mut [T] {
            v.get_mut(from..).unwrap_or_default()
        }
        Slots {
            poses: tail(&mut self.poses, from),
            lines: tail(&mut self.lines, from),
            seconds: tail(&mut self.seconds, from),
            nanoseconds: tail(&mut self.nanoseconds, from),
            ends: tail(&mut self.ends, from),
            seed: tail(&mut self.seed, from),
        }
    }

    /// Moves `count` rows from slot `from` back to slot `to`, over the slots that blank
    /// and comment lines left unused.
    fn shift(&mut self, from: usize, to: usize, count: usize) {
        fn shift<T: Copy>(v: &mut [T], from: usize, to: usize, count: usize) {
            if from + count <= v.len() {
                v.copy_within(from..from + count, to);
            }
        }
        shift(&mut self.poses, from, to, count);
        shift(&mut self.lines, from, to, count);
        shift(&mut self.seconds, from, to, count);
        shift(&mut self.nanoseconds, from, to, count);
        shift(&mut self.ends, from, to, count);
        shift(&mut self.seed, from, to, count);
    }

    /// Drops the slots from row `rows` on.
    fn truncate(&mut self, rows: usize) {
        self.poses.truncate(rows);
        self.lines.truncate(rows);
        self.seconds.truncate(rows);
        self.nanoseconds.truncate(rows);
        self.ends.truncate(rows);
        self.seed.truncate(rows);
    }
}

/// A piece's share of the output slots: one per line, in the vectors its format uses.
#[derive(Default)]
struct Slots<'a> {
    poses: &'a mut [Pose],
    lines: &'a mut [u32],
    seconds: &'a mut [f64],
    nanoseconds: &'a mut [i64],
    ends: &'a mut [usize],
    seed: &'a mut [SeedRow],
}

impl<'a> Slots<'a> {
    /// The first `count` slots; `self` keeps the rest.
    fn split_off(&mut self, count: usize) -> Slots<'a> {
        fn take<'a, T>(slots: &mut &'a mut [T], count: usize) -> &'a mut [T] {
            let all = std::mem::take(slots);
            let (head, rest) = all.split_at_mut(count.min(all.len()));
            *slots = rest;
            head
        }
        Slots {
            poses: take(&mut self.poses, count),
            lines: take(&mut self.lines, count),
            seconds: take(&mut self.seconds, count),
            nanoseconds: take(&mut self.nanoseconds, count),
            ends: take(&mut self.ends, count),
            seed: take(&mut self.seed, count),
        }
    }
}

/// What a piece wrote into its slots.
#[derive(Default)]
struct Written {
    rows: usize,
    /// The rows' time texts, back to back; the ends in the slots count from its start.
    text: String,
    /// Indexed by row in the piece.
    renormalised: Option<Renormalised>,
}

struct Parser {
    forced: Option<InputFormat>,
    format: Option<InputFormat>,
    /// A `#timestamp,...` header came before the first data line.
    euroc_header: bool,
    /// Lines consumed so far.
    line: usize,
    /// Bytes consumed so far.
    consumed: usize,
    out: Output,
}

impl Parser {
    fn new(forced: Option<InputFormat>) -> Self {
        Self {
            forced,
            format: None,
            euroc_header: false,
            line: 0,
            consumed: 0,
            out: Output::default(),
        }
    }

    /// Parses a block of whole lines (the last may lack its newline at the end of input):
    /// the lines up to the first data line one by one (they decide the format), that
    /// line, then the rest in pieces on all cores.
    ///
    /// A NUL byte fails any line it is on (it is no separator and no part of a number,
    /// and comments are checked for it), so the block is searched for one only after
    /// an error, which it then replaces: no pass over the bytes for the common case.
    fn feed(&mut self, mut block: &[u8]) -> Result<(), MotionError> {
        if self.consumed == 0 && block.starts_with(b"\xEF\xBB\xBF") {
            block = &block[3..];
            self.consumed = 3;
        }
        let start = self.consumed;
        self.feed_lines(block).or_else(|e| {
            check_no_nul(block, start)?;
            Err(e)
        })
    }

    /// [`Parser::feed`] after the byte order mark.
    fn feed_lines(&mut self, block: &[u8]) -> Result<(), MotionError> {
        let mut rest = block;
        while !rest.is_empty() && self.format.is_none() {
            let end = memchr::memchr(b'\n', rest).map_or(rest.len(), |i| i + 1);
            let at = self.consumed + (block.len() - rest.len());
            let line = text(&rest[..end], at)?;
            self.euroc_header |= is_euroc_header(line);
            if let Some(row) = parse_row(line, self.line + 1)? {
                let format = match (self.forced, row.width) {
                    (Some(f), _) => f,
                    _ if self.euroc_header || looks_euroc(line, &row) => InputFormat::Euroc,
                    (None, 4) => InputFormat::Seed,
                    (None, 8) => InputFormat::Tum,
                    (None, 12) => InputFormat::Kitti,
                    (None, found) => {
                        return Err(parse_error(
                            self.line + 1,
                            1,
                            ParseProblem::UnknownWidth { found },
                        ));
                    }
                };
                self.format = Some(format);
                // its errors come before anything later in the block
                self.parse_lines(format, &rest[..end], at)?;
            } else {
                self.line += 1;
            }
            rest = &rest[end..];
        }
        if let Some(format) = self.format {
            let start = self.consumed + (block.len() - rest.len());
            self.parse_lines(format, rest, start)?;
        }
        self.consumed += block.len();
        Ok(())
    }

    /// Parses whole lines of a known format (`start`: their offset in the input) in
    /// pieces on all cores. The lines are counted first, so that each piece knows its
    /// first line and owns a slot a line in the output, where it writes its rows; the
    /// slots of blank and comment lines are closed up after. Pieces check only what
    /// they parse: numbers and separators are ASCII, comments are checked as text,
    /// and anything else fails as a number; after any error the lines are checked as
    /// text, so that a byte that is not text is reported first, as such.
    fn parse_lines(
        &mut self,
        format: InputFormat,
        lines: &[u8],
        start: usize,
    ) -> Result<(), MotionError> {
        let pieces = split_lines(
            lines,
            PIECE.max(lines.len() / (4 * rayon::current_num_threads()).max(1)),
        );
        let mut counts: Vec<usize> = pieces
            .par_iter()
            .map(|piece| memchr::memchr_iter(b'\n', piece).count())
            .collect();
        if lines.last().is_some_and(|&b| b != b'\n') {
            // the input's last line, without its newline
            if let Some(last) = counts.last_mut() {
                *last += 1;
            }
        }
        let base = self.out.rows(format);
        self.out.grow(format, counts.iter().sum());
        let mut slots = self.out.slots_from(base);
        let mut jobs = Vec::with_capacity(pieces.len());
        for (&piece, &count) in pieces.iter().zip(&counts) {
            jobs.push((piece, self.line + 1, slots.split_off(count)));
            self.line += count;
        }
        let results: Vec<Result<Written, MotionError>> = jobs
            .into_par_iter()
            .map(|(piece, first, slots)| parse_piece(format, piece, first, slots))
            .collect();
        let mut written = Vec::with_capacity(results.len());
        for result in results {
            match result {
                Ok(w) => written.push(w),
                Err(e) => {
                    text(lines, start)?;
                    return Err(e);
                }
            }
        }
        let mut row = base;
        let mut slot = base;
        for (w, count) in written.into_iter().zip(counts) {
            if row != slot {
                self.out.shift(slot, row, w.rows);
            }
            Renormalised::merge(&mut self.out.renormalised, w.renormalised, row);
            if !w.text.is_empty() {
                let offset = self.out.text.len();
                self.out.text.push_str(&w.text);
                for end in &mut self.out.ends[row..row + w.rows] {
                    *end += offset;
                }
            }
            row += w.rows;
            slot += count;
        }
        self.out.truncate(row);
        Ok(())
    }

    fn finish(mut self) -> Result<Trajectory, MotionError> {
        let Some(format) = self.format else {
            let expected = self.forced.map_or(
                "expected poses in the seed, TUM, EuRoC, KITTI or JSON format",
                InputFormat::example,
            );
            return Err(MotionError::Empty { expected });
        };
        if format == InputFormat::Seed {
            self.assemble_seed()?;
        }
        if format == InputFormat::Kitti {
            // A matrix has no quaternion sign: choose signs that continue smoothly, so
            // alignment has nothing to flip in what the user never wrote.
            let flips = motion_core::space::alignment_flips(&self.out.poses);
            for (pose, flip) in self.out.poses.iter_mut().zip(flips) {
                if flip {
                    *pose = pose.with_flipped_sign();
                }
            }
        }
        let out = self.out;
        if out.poses.is_empty() {
            return Err(MotionError::Empty {
                expected: format.example(),
            });
        }
        Ok(Trajectory {
            timestamps: format.time_unit().map(|unit| {
                Timestamps::from_parsed(unit, out.seconds, out.nanoseconds, out.text, out.ends)
            }),
            poses: out.poses,
            format,
            lines: out.lines,
            renormalised: out.renormalised,
            notes: Vec::new(),
        })
    }

    /// Pairs rotation row `k` with translation row `N + k`.
    fn assemble_seed(&mut self) -> Result<(), MotionError> {
        let rows = std::mem::take(&mut self.out.seed);
        if rows.len() % 2 == 1 {
            let last = rows[rows.len() - 1].line as usize;
            return Err(parse_error(
                last,
                1,
                ParseProblem::OddRowCount { rows: rows.len() },
            ));
        }
        let (rotations, translations) = rows.split_at(rows.len() / 2);
        let poses = rotations
            .par_iter()
            .zip(translations)
            .with_min_len(1 << 14)
            .map(|(r, t)| {
                if t.values[3].abs() > TRANSLATION_W_TOLERANCE {
                    let problem = ParseProblem::TranslationW { found: t.values[3] };
                    return Err(parse_error(t.line as usize, t.w_column as usize, problem));
                }
                let pose = make_pose(
                    r.values,
                    [t.values[0], t.values[1], t.values[2]],
                    r.line as usize,
                    b"",
                    0,
                )?;
                Ok((pose, norm4(&r.values)))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut renormalised = None;
        for (k, (_, norm)) in poses.iter().enumerate() {
            Renormalised::note(&mut renormalised, k, *norm);
        }
        self.out.renormalised = renormalised;
        self.out.poses = poses.into_iter().map(|(p, _)| p).collect();
        self.out.lines = rotations.iter().map(|r| r.line).collect();
        Ok(())
    }
}

/// Splits bytes into pieces of about `size` bytes that end at line ends.
fn split_lines(bytes: &[u8], size: usize) -> Vec<&[u8]> {
    let mut pieces = Vec::new();
    let mut offset = 0;
    while bytes.len() - offset > size {
        match memchr::memchr(b'\n', &bytes[offset + size..]) {
            Some(i) => {
                let end = offset + size + i + 1;
                pieces.push(&bytes[offset..end]);
                offset = end;
            }
            None => break,
        }
    }
    if offset < bytes.len() {
        pieces.push(&bytes[offset..]);
    }
    pieces
}

/// The bytes as text, or where they stop being text (`offset`: of `bytes` in the input).
fn text(bytes: &[u8], offset: usize) -> Result<&str, MotionError> {
    std::str::from_utf8(bytes).map_err(|e| MotionError::Binary {
        offset: offset + e.valid_up_to(),
        byte: bytes[e.valid_up_to()],
    })
}

fn parse_piece(
    format: InputFormat,
    piece: &[u8],
    first_line: usize,
    mut slots: Slots<'_>,
) -> Result<Written, MotionError> {
    let mut written = Written::default();
    // time texts: the numbers' ASCII bytes, made a string once
    let mut times = Vec::with_capacity(if slots.ends.is_empty() {
        0
    } else {
        24 * slots.ends.len()
    });
    let mut at = 0;
    let mut line_no = first_line;
    // one row, reused: only its first `width` values are read
    let mut row = Row::new();
    // rows before this one have checked poses
    let mut checked = 0;
    let quaternions = matches!(format, InputFormat::Tum | InputFormat::Euroc);
    let stamps = format == InputFormat::Euroc;
    while at < piece.len() {
        let added = scan_row(&piece[at..], line_no, &mut row, stamps).and_then(|len| {
            if row.width > 0 {
                let line = &piece[at..at + len];
                add_row(
                    format,
                    &row,
                    line,
                    line_no,
                    &mut slots,
                    &mut written,
                    &mut times,
                )?;
            }
            Ok(len)
        });
        let len = match added {
            Ok(len) => len,
            Err(e) => {
                // a bad pose on an earlier line comes first
                if quaternions {
                    check_poses(piece, first_line, &mut slots, &mut written, checked)?;
                }
                return Err(e);
            }
        };
        if quaternions && written.rows - checked == CHECK_BATCH {
            check_poses(piece, first_line, &mut slots, &mut written, checked)?;
            checked = written.rows;
        }
        at += len;
        line_no += 1;
    }
    if quaternions {
        check_poses(piece, first_line, &mut slots, &mut written, checked)?;
    }
    written.text = String::from_utf8(times).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        MotionError::Binary {
            offset: at,
            byte: e.as_bytes()[at],
        }
    })?;
    Ok(written)
}

/// Rows whose quaternions are checked and normalised at once: many rows' divisions
/// and square roots overlap, and their poses are still in the cache.
const CHECK_BATCH: usize = 64;

/// Checks and normalises the quaternions of a piece's rows from `from` on (made by
/// [`add_row`] with [`Pose::unchecked_xyzw`]), noting their norms; a bad one is
/// reported at its line, which is found again in `piece` (starting at line
/// `first_line`) to give the column.
fn check_poses(
    piece: &[u8],
    first_line: usize,
    slots: &mut Slots<'_>,
    written: &mut Written,
    from: usize,
) -> Result<(), MotionError> {
    for k in from..written.rows {
        let raw = slots.poses[k];
        match raw.checked() {
            Ok(pose) => {
                Renormalised::note(&mut written.renormalised, k, norm4(&raw.rotation_xyzw()));
                slots.poses[k] = pose;
            }
            Err(problem) => {
                let line_no = slots.lines[k] as usize;
                let start = match line_no.checked_sub(first_line + 1) {
                    Some(before) => memchr::memchr_iter(b'\n', piece)
                        .nth(before)
                        .map_or(piece.len(), |i| i + 1),
                    None => 0,
                };
                let line = &piece[start..];
                let line = &line[..memchr::memchr(b'\n', line).map_or(line.len(), |i| i + 1)];
                let mut row = Row::new();
                scan_row(line, line_no, &mut row, false)?;
                let column = char_column(line, row.starts[4] as usize);
                return Err(parse_error(line_no, column, problem.into()));
            }
        }
    }
    Ok(())
}

/// Turns one row of the right width into a pose (or a seed row), written to the
/// piece's next slot; its time text goes to `times`.
fn add_row(
    format: InputFormat,
    row: &Row,
    line: &[u8],
    line_no: usize,
    slots: &mut Slots<'_>,
    out: &mut Written,
    times: &mut Vec<u8>,
) -> Result<(), MotionError> {
    let v = &row.values;
    let expected = format.width().unwrap_or(0);
    let fits = match format {
        // further columns (velocities, biases) are ignored
        InputFormat::Euroc => row.width >= expected,
        _ => row.width == expected,
    };
    if !fits {
        // an extra value is pointed at; a missing one, at the line's end
        let column = if row.width > expected {
            row.starts[expected] as usize
        } else {
            std::str::from_utf8(line).map_or(line.len(), |l| l.trim_end().len())
        };
        let problem = match format {
            InputFormat::Euroc => ParseProblem::TooFewColumns {
                found: row.width,
                expected,
            },
            _ => ParseProblem::WrongWidth {
                found: row.width,
                expected,
                format,
            },
        };
        return Err(parse_error(line_no, char_column(line, column), problem));
    }
    let lno = u32::try_from(line_no).unwrap_or(u32::MAX);
    let k = out.rows;
    match format {
        InputFormat::Seed => {
            slots.seed[k] = SeedRow {
                values: [v[0], v[1], v[2], v[3]],
                line: lno,
                w_column: char_column(line, row.starts[3] as usize) as u32,
            };
        }
        InputFormat::Tum => {
            // checked by `check_poses`
            slots.poses[k] = Pose::unchecked_xyzw([v[4], v[5], v[6], v[7]], [v[1], v[2], v[3]]);
            slots.seconds[k] = v[0];
            push_time(times, line, row);
            slots.ends[k] = times.len();
            slots.lines[k] = lno;
        }
        InputFormat::Euroc => {
            let text = row.first(line);
            // the common stamp (up to 19 digits), read by the scan
            let fast = row.stamp.and_then(|ns| i64::try_from(ns).ok());
            let ns = fast
                .or_else(|| std::str::from_utf8(text).ok().and_then(parse_nanoseconds))
                .ok_or_else(|| {
                    let problem = ParseProblem::Time(TimeProblem::NotNanoseconds {
                        found: shorten(&String::from_utf8_lossy(text)),
                    });
                    parse_error(line_no, char_column(line, row.starts[0] as usize), problem)
                })?;
            // scalar first in the file, scalar last here; checked by `check_poses`
            slots.poses[k] = Pose::unchecked_xyzw([v[5], v[6], v[7], v[4]], [v[1], v[2], v[3]]);
            slots.nanoseconds[k] = ns;
            push_time(times, line, row);
            slots.ends[k] = times.len();
            slots.lines[k] = lno;
        }
        InputFormat::Kitti => {
            let r = Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
            let t = Vector3::new(v[3], v[7], v[11]);
            let pose = Pose::try_from_rotation_matrix(&r, t, ROTATION_TOLERANCE).map_err(
                |(deviation, determinant)| {
                    parse_error(
                        line_no,
                        1,
                        ParseProblem::NotARotation {
                            deviation,
                            determinant,
                        },
                    )
                },
            )?;
            slots.poses[k] = pose;
            slots.lines[k] = lno;
        }
        InputFormat::Json | InputFormat::Mcap | InputFormat::Rosbag2 | InputFormat::Rosbag1 => {
            unreachable!("JSON and bags are not parsed by lines")
        }
    }
    out.rows += 1;
    Ok(())
}

/// Appends the text of the row's first value (its time) to `times`: a fixed 32-byte
/// window of the line then cut back, when the line has one (a copy of known size,
/// where a copy of the text's own length calls memcpy).
#[inline]
fn push_time(times: &mut Vec<u8>, line: &[u8], row: &Row) {
    let text = row.first(line);
    let start = row.starts[0] as usize;
    match line.get(start..).and_then(<[u8]>::first_chunk::<32>) {
        Some(window) if text.len() <= window.len() => {
            let len = times.len();
            times.extend_from_slice(window);
            times.truncate(len + text.len());
        }
        _ => times.extend_from_slice(text),
    }
}

fn norm4(q: &[f64; 4]) -> f64 {
    q.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The pose of a row; a bad pose is reported at byte `offset` of `line` (the column
/// is counted only then).
fn make_pose(
    q: [f64; 4],
    t: [f64; 3],
    line_no: usize,
    line: &[u8],
    offset: u32,
) -> Result<Pose, MotionError> {
    Pose::try_from_xyzw(q, t)
        .map_err(|problem| parse_error(line_no, char_column(line, offset as usize), problem.into()))
}

/// The values of a line of text, or `None` for a blank or comment line.
fn parse_row(line: &str, line_no: usize) -> Result<Option<Row>, MotionError> {
    let mut row = Row::new();
    scan_row(line.as_bytes(), line_no, &mut row, false)?;
    Ok((row.width > 0).then_some(row))
}

/// Reads the values of the line that `bytes` starts with into `row` (none for a
/// blank or comment line); the line's length with its newline. A plain decimal is found and
/// parsed in one pass, the common one in the loop itself ([`parse_fast`]), any other
/// by [`other_number`] ([`parse_decimal`], then `fast_float2::parse_partial`; only a
/// bad field is scanned again, to say what is wrong with it), so that the loop keeps
/// its position and count in registers. Comments are checked as text; a byte that is not fails the
/// line (and is then reported by the caller, which checks its lines as text).
/// With `stamp`, a first value of at most 19 digits is read as an integer too
/// ([`Row::stamp`]), its value the same.
#[inline]
fn scan_row(
    bytes: &[u8],
    line_no: usize,
    row: &mut Row,
    stamp: bool,
) -> Result<usize, MotionError> {
    row.stamp = None;
    // the count and the position stay in registers; the row is only written
    let mut width = 0;
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        if b == b'\n' {
            i += 1;
            break;
        }
        if is_separator(b) {
            i += 1;
            continue;
        }
        if b == b'#' {
            i = skip_comment(bytes, i)?;
            continue;
        }
        let start = i;
        if stamp
            && width == 0
            && let Some((ns, n)) =
                parse_integer(&bytes[i..]).filter(|&(_, n)| ends_field(bytes, i + n))
        {
            // what parse_decimal gives an integer below 10^19: one rounding
            row.values[0] = ns as f64;
            row.starts[0] = start as u32;
            i += n;
            row.first_end = i as u32;
            row.stamp = Some(ns);
            width = 1;
            continue;
        }
        // the common number in the loop itself, anything else in a function of its own
        let value;
        (value, i) = match parse_fast(&bytes[i..]) {
            Some((v, n)) if v.is_finite() && ends_field(bytes, i + n) => (v, i + n),
            _ => other_number(bytes, i, line_no)?,
        };
        if width == 0 {
            row.first_end = i as u32;
        }
        if width < 13 {
            row.starts[width] = start as u32;
        }
        if width < 12 {
            row.values[width] = value;
        }
        width += 1;
    }
    row.width = width;
    Ok(i)
}

/// Whether a field ending at `bytes[i]` ends there: at a separator, a comment or the
/// input's end.
#[inline]
fn ends_field(bytes: &[u8], i: usize) -> bool {
    bytes.get(i).is_none_or(|&b| is_separator(b) || b == b'#')
}

/// The end of the comment at `bytes[i]` (its newline, or the input's end), checked to be
/// text without NUL bytes (the caller then finds where the NUL is).
#[cold]
fn skip_comment(bytes: &[u8], i: usize) -> Result<usize, MotionError> {
    let end = memchr::memchr(b'\n', &bytes[i..]).map_or(bytes.len(), |n| i + n);
    check_no_nul(&bytes[i..end], i)?;
    text(&bytes[i..end], i)?;
    Ok(end)
}

/// The value and end of the field at `bytes[i]` that [`parse_fast`] does not read: a
/// plain decimal that [`parse_decimal`] reads (more than 19 digits, a long exponent,
/// near the input's end), else a number that fast_float2 reads whole, else what is
/// wrong with it, at its line and column.
#[cold]
#[inline(never)]
fn other_number(bytes: &[u8], i: usize, line_no: usize) -> Result<(f64, usize), MotionError> {
    if let Some((v, n)) = parse_decimal(&bytes[i..])
        && v.is_finite()
        && ends_field(bytes, i + n)
    {
        return Ok((v, i + n));
    }
    match fast_float2::parse_partial::<f64, _>(&bytes[i..]) {
        Ok((v, n)) if v.is_finite() && ends_field(bytes, i + n) => Ok((v, i + n)),
        _ => {
            let mut end = i;
            while !ends_field(bytes, end) {
                end += 1;
            }
            let field = String::from_utf8_lossy(&bytes[i..end]);
            let value =
                parse_number(&field).map_err(|p| parse_error(line_no, char_column(bytes, i), p))?;
            Ok((value, end))
        }
    }
}

/// `#timestamp,...` or `#timestamp [ns],...`: EuRoC's header (TUM's `# timestamp tx ..`
/// has no comma).
fn is_euroc_header(line: &str) -> bool {
    line.trim_start()
        .strip_prefix('#')
        .is_some_and(|h| h.trim_start().starts_with("timestamp") && h.contains(','))
}

/// A comma-separated data line whose first value is an integer: EuRoC when the width
/// fits no other format, or when the integer has the 16 or more digits of nanoseconds
/// since 1970.
fn looks_euroc(line: &str, row: &Row) -> bool {
    let first = row.first_str(line);
    line.contains(',')
        && first.bytes().all(|b| b.is_ascii_digit())
        && row.width >= 8
        && (first.len() >= 16 || !matches!(row.width, 8 | 12))
}

#[inline]
fn is_separator(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b',' | b'\r' | b'\n' | b'\x0b' | b'\x0c')
}

/// A finite number, or what is wrong with the text.
fn parse_number(field: &str) -> Result<f64, ParseProblem> {
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        // "1e400" overflows; "inf" and "NaN" are literals without digits
        Ok(_) if field.bytes().any(|b| b.is_ascii_digit()) => Err(ParseProblem::TooLarge {
            found: field.to_string(),
        }),
        Ok(_) => Err(ParseProblem::NotFinite {
            found: field.to_string(),
        }),
        Err(_) => Err(ParseProblem::NotANumber {
            found: shorten(field),
        }),
    }
}

/// Long junk is cut for messages.
fn shorten(field: &str) -> String {
    match field.char_indices().nth(40) {
        Some((i, _)) => format!("{}...", &field[..i]),
        None => field.to_string(),
    }
}

/// The 1-based character column of byte offset `offset` in `line`.
fn char_column(line: &[u8], offset: usize) -> usize {
    let offset = offset.min(line.len());
    match std::str::from_utf8(&line[..offset]) {
        Ok(prefix) => prefix.chars().count() + 1,
        Err(_) => offset + 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse_poses(text.as_bytes(), None).unwrap_err().to_string()
    }

    #[test]
    fn seed_pairs_rotation_and_translation_rows() {
        let text = "# two poses\n0 0 0 1\n0, 0, 1, 1\n\n1 2 3 0\n4 5 6 0 # done\n";
        let t = parse_poses(text.as_bytes(), None).unwrap();
        assert_eq!(t.format, InputFormat::Seed);
        assert_eq!(t.poses.len(), 2);
        assert_eq!(t.poses[1].translation().as_slice(), &[4., 5., 6.]);
        assert!((t.poses[1].rotation_xyzw()[2] - 0.5f64.sqrt()).abs() < 1e-15);
        assert_eq!((t.line_of(0), t.line_of(1)), (Some(2), Some(3)));
        let r = t.renormalised.unwrap();
        assert_eq!((r.count, r.worst_pose), (1, 1));
        assert_eq!(t.timestamps, None);
    }

    #[test]
    fn kitti_quaternion_signs_are_continuous() {
        // a turn about z through 180 degrees: w changes sign, the chosen signs must not jump
        let mut text = String::new();
        for k in 0..=40 {
            let a = k as f64 * 0.1;
            let (c, s) = (a.cos(), a.sin());
            text.push_str(&format!("{c} {} 0 0 {s} {c} 0 0 0 0 1 0\n", -s));
        }
        let t = parse_poses(text.as_bytes(), None).unwrap();
        for w in t.poses.windows(2) {
            assert!(w[0].rotation().coords.dot(&w[1].rotation().coords) > 0.0);
        }
        assert!(
            motion_core::space::alignment_flips(&t.poses)
                .iter()
                .all(|f| !f)
        );
    }

    #[test]
    fn kitti_rows_become_poses() {
        let text = "1 0 0 5 0 1 0 6 0 0 1 7\n0 -1 0 1 1 0 0 2 0 0 1 3\n";
        let t = parse_poses(text.as_bytes(), None).unwrap();
        assert_eq!(t.format, InputFormat::Kitti);
        assert!((t.poses[1].to_matrix()[(0, 1)] + 1.0).abs() < 1e-15);
        assert_eq!(t.poses[0].translation().as_slice(), &[5., 6., 7.]);
    }

    #[test]
    fn errors_name_line_and_column() {
        assert_eq!(
            err("0 0 0 1\n1 2 3\n"),
            "line 2, column 6: found 3 values on this line, expected 4 like the lines before it (seed format)"
        );
        assert_eq!(
            err("0 0 0 1\n0 0 0 1\n1 2 3 0\n"),
            "line 3, column 1: the seed format needs N rotation rows then N translation rows, but the file has 3 rows (an odd number)"
        );
        assert_eq!(
            err("0 0 0 1\n1 2 3 1\n"),
            "line 2, column 7: the fourth value of a translation row (`x y z 0`) must be 0, found 1"
        );
        assert!(
            err("0 0 0 1\n0 NaN 0 1\n")
                .starts_with("line 2, column 3: `NaN` is not a finite number")
        );
        assert!(
            err("0 0 0 1\n0 1e400 0 1\n").starts_with("line 2, column 3: `1e400` is too large")
        );
        assert!(
            err("0 0 0 0\n1 2 3 0\n")
                .starts_with("line 1, column 1: the rotation quaternion has norm 0e0")
        );
        assert!(
            err("1 2 3 4 5\n")
                .starts_with("line 1, column 1: found 5 values on the first line, expected 4")
        );
        assert!(err("0 0 0 1\n0 0 0 1 0 0 0 1\n").starts_with("line 2, column 9: found 8 values"));
        assert!(
            err("1 0 0 5 0 1 0 6 0 0 2 7\n")
                .starts_with("line 1, column 1: the 3x3 block is not a rotation")
        );
        assert!(err("").starts_with("the input holds no poses"));
        assert!(err("# nothing\n\n").starts_with("the input holds no poses"));
        assert_eq!(
            err("0 0 0 1\n\u{e9}t\u{e9} 0 0 1\n"),
            "line 2, column 1: expected a number, found `\u{e9}t\u{e9}`"
        );
    }

    #[test]
    fn binary_input_is_reported_at_its_byte() {
        let e = parse_poses(b"0 0 0 1\n\0\x01", None).unwrap_err();
        assert!(
            matches!(e, MotionError::Binary { offset: 8, byte: 0 }),
            "{e}"
        );
        // found without a pass of their own: in a comment, after a bad line, in the
        // header lines, in a stream, in a long line without newline, first of all
        let nul_at = |text: &[u8]| {
            let streamed = read_poses(std::io::BufReader::with_capacity(3, text), None);
            let offsets = [parse_poses(text, None), streamed].map(|read| match read {
                Err(MotionError::Binary { offset, byte: 0 }) => offset,
                other => panic!("{:?}", other.map(|t| t.poses.len())),
            });
            assert_eq!(offsets[0], offsets[1]);
            offsets[0]
        };
        assert_eq!(nul_at(b"0 0 0 1 # a\0b\n0 0 0 1\n"), 11);
        assert_eq!(nul_at(b"0 0 0 1\n0 0 x 1\n0 0 0 1\n0 0\x000 1\n"), 27);
        assert_eq!(nul_at(b"# a\0\n0 0 0 1\n"), 3);
        assert_eq!(nul_at(b"\xEF\xBB\xBF\x000 0 0 1\n"), 3);
        assert_eq!(nul_at(b"1 2 3\n\xff\0"), 7);
        let mut long = vec![b'1'; MAX_LINE + BLOCK];
        long[MAX_LINE + 7] = 0;
        assert_eq!(nul_at(&long), MAX_LINE + 7);
        let e = parse_poses(b"0 0 0 1\n\xff\xfe", None).unwrap_err();
        assert!(
            matches!(
                e,
                MotionError::Binary {
                    offset: 8,
                    byte: 0xff
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn streaming_matches_in_memory_across_blocks() {
        // more than one block and many pieces
        let mut text = String::from("# TUM\n");
        let mut k = 0;
        while text.len() < BLOCK + 3 * PIECE {
            let a = k as f64 * 1e-3;
            text.push_str(&format!(
                "{} {} {} 0.5 0 0 {} {}\n",
                k,
                a.cos(),
                a.sin(),
                (a / 2.0).sin(),
                (a / 2.0).cos()
            ));
            k += 1;
        }
        let whole = parse_poses(text.as_bytes(), None).unwrap();
        let streamed = read_poses(
            std::io::BufReader::with_capacity(1000, text.as_bytes()),
            None,
        )
        .unwrap();
        assert_eq!(whole.poses.len(), k);
        assert_eq!(whole, streamed);
        assert_eq!(whole.line_of(k - 1), Some(k + 1));
        // an error far in is reported at its line
        let bad = text.replacen(&format!("\n{} ", k - 5), &format!("\n{} x", k - 5), 1);
        let e = parse_poses(bad.as_bytes(), None).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("line {}, column ", k - 5 + 2)),
            "{e}"
        );
    }

    #[test]
    fn pieces_join_their_rows_and_time_texts_in_order() {
        // many pieces, comment and blank lines closed up between them, some lines
        // ending in CRLF: every row keeps its own time text, line and values
        let mut text = String::new();
        let mut expected = Vec::new();
        let mut line = 0;
        while text.len() < 3 * PIECE + 1000 {
            line += 1;
            if line % 97 == 0 {
                text.push_str("# a comment 1 2 3\n");
            } else if line % 101 == 0 {
                text.push_str(" \r\n");
            } else {
                let time = format!(
                    "{}.{:0w$}",
                    1_311_868_229 + line,
                    line % 1000,
                    w = 1 + line % 5
                );
                let end = if line % 7 == 0 { "\r\n" } else { "\n" };
                text.push_str(&format!("{time} {line} -2.5e-3 3 0 0 0 1{end}"));
                expected.push((time, line));
            }
        }
        for read in [
            parse_poses(text.as_bytes(), None).unwrap(),
            read_poses(
                std::io::BufReader::with_capacity(777, text.as_bytes()),
                None,
            )
            .unwrap(),
        ] {
            let times = read.timestamps.as_ref().unwrap();
            assert_eq!(times.len(), expected.len());
            for (k, (time, line)) in expected.iter().enumerate() {
                assert_eq!(times.text(k), time);
                assert_eq!(read.line_of(k), Some(*line));
                assert_eq!(
                    read.poses[k].translation().as_slice(),
                    &[*line as f64, -2.5e-3, 3.0]
                );
            }
        }
    }

    const EUROC_HEAD: &str = "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1]\n";

    #[test]
    fn euroc_reads_scalar_first_with_exact_nanoseconds() {
        let text = format!(
            "{EUROC_HEAD}1403636579758555392, 1, 2, 3, 0, 0, 0, 1, 9.5\n1403636579763555584,4,5,6,1,0,0,0,0.1,0.2\n"
        );
        let t = parse_poses(text.as_bytes(), None).unwrap();
        assert_eq!(t.format, InputFormat::Euroc);
        // w x y z = 0 0 0 1: a half turn about z, stored x y z w
        assert_eq!(t.poses[0].rotation_xyzw(), [0., 0., 1., 0.]);
        assert_eq!(t.poses[1].rotation_xyzw(), [0., 0., 0., 1.]);
        assert_eq!(t.poses[1].translation().as_slice(), &[4., 5., 6.]);
        let times = t.timestamps.as_ref().unwrap();
        assert_eq!(
            times.nanoseconds(),
            Some(&[1_403_636_579_758_555_392, 1_403_636_579_763_555_584][..])
        );
        assert_eq!(times.text(1), "1403636579763555584");
        assert_eq!(times.seconds_since_first(1), 0.005_000_192);
        // a header is not needed when the stamps look like nanoseconds
        let bare = "1403636579758555392,1,2,3,1,0,0,0\n";
        assert_eq!(
            parse_poses(bare.as_bytes(), None).unwrap().format,
            InputFormat::Euroc
        );
        // nor when the width fits no other format
        let wide = "5,1,2,3,1,0,0,0,0,0,0,0,0,0,0,0,0\n";
        assert_eq!(
            parse_poses(wide.as_bytes(), None).unwrap().format,
            InputFormat::Euroc
        );
        // TUM's own header is not EuRoC's, and comma TUM with small times stays TUM
        let tum = "# timestamp tx ty tz qx qy qz qw\n1,1,2,3,0,0,0,1\n";
        assert_eq!(
            parse_poses(tum.as_bytes(), None).unwrap().format,
            InputFormat::Tum
        );
        let forced = parse_poses(b"1,1,2,3,1,0,0,0\n", Some(InputFormat::Euroc)).unwrap();
        assert_eq!(forced.poses[0].rotation_xyzw(), [0., 0., 0., 1.]);
    }

    #[test]
    fn euroc_errors_name_line_and_column() {
        let e = |body: &str| err(&format!("{EUROC_HEAD}{body}"));
        assert_eq!(
            e("1,1,2,3,1,0,0,0\n2,1,2,3,1,0,0\n"),
            "line 3, column 14: found 7 values on this line, expected at least 8 (euroc format: `timestamp,px,py,pz,qw,qx,qy,qz`, further columns ignored)"
        );
        assert!(
            e("1,1,2,3,1,0,0,0\n2.5, 1,2,3,1,0,0,0\n")
                .starts_with("line 3, column 1: `2.5` is not a time in nanoseconds"),
        );
        assert!(
            e("-1,1,2,3,1,0,0,0\n")
                .starts_with("line 2, column 1: `-1` is not a time in nanoseconds")
        );
        assert!(
            e("1, 1, 2, 3, 0, 0, 0, 0\n")
                .starts_with("line 2, column 13: the rotation quaternion has norm 0e0")
        );
        assert!(e("").starts_with("the input holds no poses"));
    }

    #[test]
    fn times_files_one_per_line_or_poses() {
        let t = read_times(
            &b"# times\n\n0.5\n  1.25 # c\n1.25\n"[..],
            TimeUnit::Seconds,
        )
        .unwrap();
        assert_eq!(t.seconds(), Some(&[0.5, 1.25, 1.25][..]));
        assert_eq!(t.text(1), "1.25");
        let ns = read_times(&b"1403636579758555392\n7\n"[..], TimeUnit::Nanoseconds).unwrap();
        assert_eq!(ns.nanoseconds(), Some(&[1_403_636_579_758_555_392, 7][..]));
        // a TUM file's times, as nanoseconds for EuRoC input
        let tum = b"# timestamp tx ty tz qx qy qz qw\n1311868229.5760 0 0 0 0 0 0 1\n";
        let t = read_times(&tum[..], TimeUnit::Nanoseconds).unwrap();
        assert_eq!(t.nanoseconds(), Some(&[1_311_868_229_576_000_000][..]));
        let t = read_times(&tum[..], TimeUnit::Seconds).unwrap();
        assert_eq!(t.text(0), "1311868229.5760");
        let json = br#"{"poses": [{"rotation": [0,0,0,1], "translation": [0,0,0], "time": 2.5}]}"#;
        assert_eq!(
            read_times(&json[..], TimeUnit::Seconds).unwrap().seconds(),
            Some(&[2.5][..])
        );
        let bad = |text: &[u8], unit| read_times(text, unit).unwrap_err().to_string();
        assert_eq!(
            bad(b"1\nx\n", TimeUnit::Seconds),
            "line 2, column 1: expected a number, found `x`"
        );
        assert!(
            bad(b"1\n  NaN\n", TimeUnit::Seconds)
                .starts_with("line 2, column 3: `NaN` is not a finite number")
        );
        assert!(
            bad(b"1\n2.5\n", TimeUnit::Nanoseconds)
                .starts_with("line 2, column 1: `2.5` is not a time in nanoseconds")
        );
        assert!(
            bad(b"# none\n\n", TimeUnit::Seconds)
                .starts_with("the input holds no poses: expected one time per line")
        );
        assert!(
            bad(b"1 0 0 0 0 1 0 0 0 0 1 0\n", TimeUnit::Seconds)
                .starts_with("this kitti pose file carries no timestamps")
        );
        assert!(
            bad(b"-1.5 0 0 0 0 0 0 1\n", TimeUnit::Nanoseconds)
                .starts_with("line 1, column 1: `-1.5` is not a time in nanoseconds")
        );
    }

    #[test]
    fn bad_quaternions_are_found_in_order_in_batches() {
        // quaternions are checked a batch of rows at a time, after the rows are read
        let lines = |bad: &[(usize, &str)]| {
            let mut text = String::from("# t x y z qx qy qz qw\n");
            for k in 0..300 {
                match bad.iter().find(|(at, _)| *at == k) {
                    Some((_, line)) => text.push_str(line),
                    None => text.push_str(&format!("{k} 1 2 3 0 0 0 1")),
                }
                text.push('\n');
            }
            text
        };
        let zero = "7.5 1 2 3  0 0 0 0";
        assert!(
            err(&lines(&[(150, zero)]))
                .starts_with("line 152, column 12: the rotation quaternion has norm 0e0")
        );
        // before a bad number later in the same batch, or a wrong width
        assert!(
            err(&lines(&[(129, zero), (130, "1 2 3 x 0 0 0 1")]))
                .starts_with("line 131, column 12")
        );
        assert!(err(&lines(&[(10, zero), (70, "1 2 3")])).starts_with("line 12, column 12"));
        assert!(
            err(&lines(&[(70, zero), (10, "1 2 3")]))
                .starts_with("line 12, column 6: found 3 values")
        );
        // the last rows of a piece
        assert!(err(&lines(&[(299, zero)])).starts_with("line 301, column 12"));
        let e = err(&lines(&[(200, "1 2 3 4 0 NaN 0 1")]));
        assert!(
            e.starts_with("line 202, column 11: `NaN` is not a finite number"),
            "{e}"
        );
    }

    #[test]
    fn forced_format_checks_width() {
        let e = parse_poses(b"0 0 0 1\n", Some(InputFormat::Tum))
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected 8"), "{e}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]

        #[test]
        fn parsing_arbitrary_bytes_never_panics(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..300)) {
            let _ = parse_poses(&bytes, None);
        }

        #[test]
        fn parsing_number_soup_never_panics(text in "[0-9eE.+\\-, \n#a-z{}\\[\\]\"]{0,200}") {
            let _ = parse_poses(text.as_bytes(), None);
        }
    }
}
