//! Text pose formats, parsed in blocks of whole lines, each block split across the
//! cores.

use std::io::Read;

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use super::{InputFormat, Renormalised, Trajectory, json};
use crate::error::ParseProblem;
use crate::{MotionError, Pose, ROTATION_TOLERANCE};

/// Bytes read per block.
const BLOCK: usize = 8 << 20;
/// Lines longer than this are not pose lines.
const MAX_LINE: usize = 1 << 20;
/// Bytes per parallel piece of a block, at least.
const PIECE: usize = 256 << 10;
/// The fourth value of a seed translation row must be zero to within this.
const TRANSLATION_W_TOLERANCE: f64 = 1e-12;

/// Parses poses from bytes in memory; `format` forces a format, else it is detected
/// (JSON by a leading `{`, text formats by the first line's width).
///
/// ```
/// use motion_core::io::{parse_poses, InputFormat};
/// let tum = b"# time x y z qx qy qz qw\n0.0 1 2 3 0 0 0 1\n0.5 1 2 4 0 0 0 1\n";
/// let read = parse_poses(tum, None).unwrap();
/// assert_eq!(read.format, InputFormat::Tum);
/// assert_eq!(read.timestamps, Some(vec![0.0, 0.5]));
/// assert_eq!(read.line_of(1), Some(3));
///
/// let err = parse_poses(b"0 0 0 1\n0 0 x 1\n", None).unwrap_err();
/// assert_eq!(err.to_string(), "line 2, column 5: expected a number, found `x`");
/// ```
///
/// # Errors
/// As [`read_poses`].
pub fn parse_poses(bytes: &[u8], format: Option<InputFormat>) -> Result<Trajectory, MotionError> {
    read_poses(bytes, format)
}

/// Reads poses from a stream, block by block: memory holds the poses and one block,
/// never the whole text (JSON excepted).
///
/// # Errors
/// [`MotionError::Parse`] with the line, column and [`ParseProblem`](crate::ParseProblem)
/// of the first bad value; [`MotionError::Empty`] for an input without poses,
/// [`MotionError::Binary`] for one that is not text, [`MotionError::Io`] when
/// reading fails.
pub fn read_poses<R: Read>(
    mut reader: R,
    format: Option<InputFormat>,
) -> Result<Trajectory, MotionError> {
    let mut parser = Parser::new(format);
    let mut buf: Vec<u8> = Vec::new();
    loop {
        let before = buf.len();
        let n = reader.by_ref().take(BLOCK as u64).read_to_end(&mut buf)?;
        check_no_nul(&buf[before..], parser.consumed + before)?;
        let eof = n == 0;
        if parser.format.is_none() && wants_json(format, &buf) {
            reader.read_to_end(&mut buf)?;
            check_no_nul(&buf, parser.consumed)?;
            return json::parse(&buf);
        }
        if eof {
            parser.feed(&buf)?;
            return parser.finish();
        }
        match memchr::memrchr(b'\n', &buf) {
            Some(last) => {
                parser.feed(&buf[..=last])?;
                buf.drain(..=last);
            }
            None if buf.len() > MAX_LINE => {
                return Err(parse_error(
                    parser.line + 1,
                    1,
                    ParseProblem::LineTooLong { limit: MAX_LINE },
                ));
            }
            None => {}
        }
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
    width: usize,
}

/// A seed row kept until the file's end tells rotations from translations.
#[derive(Clone, Copy)]
struct SeedRow {
    values: [f64; 4],
    line: u32,
    /// Column of the fourth value.
    w_column: u32,
}

#[derive(Default)]
struct Output {
    poses: Vec<Pose>,
    timestamps: Vec<f64>,
    lines: Vec<u32>,
    seed: Vec<SeedRow>,
    renormalised: Option<Renormalised>,
}

impl Output {
    fn append(&mut self, other: Output) {
        let offset = self.poses.len();
        Renormalised::merge(&mut self.renormalised, other.renormalised, offset);
        self.poses.extend(other.poses);
        self.timestamps.extend(other.timestamps);
        self.lines.extend(other.lines);
        self.seed.extend(other.seed);
    }
}

struct Parser {
    forced: Option<InputFormat>,
    format: Option<InputFormat>,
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
            line: 0,
            consumed: 0,
            out: Output::default(),
        }
    }

    /// Parses a block of whole lines (the last may lack its newline at the end of input).
    fn feed(&mut self, mut block: &[u8]) -> Result<(), MotionError> {
        if self.consumed == 0 && block.starts_with(b"\xEF\xBB\xBF") {
            block = &block[3..];
            self.consumed = 3;
        }
        if let Err(e) = std::str::from_utf8(block) {
            let offset = e.valid_up_to();
            return Err(MotionError::Binary {
                offset: self.consumed + offset,
                byte: block[offset],
            });
        }
        let text = std::str::from_utf8(block).unwrap_or_default();
        let mut rest = text;
        if self.format.is_none() {
            // Lines up to the first data line decide the format.
            while !rest.is_empty() && self.format.is_none() {
                let end = rest.find('\n').map_or(rest.len(), |i| i + 1);
                let (line, tail) = rest.split_at(end);
                self.line += 1;
                if let Some(row) = parse_row(line, self.line)? {
                    let format = match (self.forced, row.width) {
                        (Some(f), _) => f,
                        (None, 4) => InputFormat::Seed,
                        (None, 8) => InputFormat::Tum,
                        (None, 12) => InputFormat::Kitti,
                        (None, found) => {
                            return Err(parse_error(
                                self.line,
                                1,
                                ParseProblem::UnknownWidth { found },
                            ));
                        }
                    };
                    self.format = Some(format);
                    let mut out = Output::default();
                    add_row(format, &row, line, self.line, &mut out)?;
                    self.out.append(out);
                }
                rest = tail;
            }
        }
        let Some(format) = self.format else {
            self.consumed += block.len();
            return Ok(());
        };
        let pieces = split_lines(
            rest,
            PIECE.max(rest.len() / (4 * rayon::current_num_threads()).max(1)),
        );
        let mut first_lines = Vec::with_capacity(pieces.len());
        let mut line = self.line;
        for piece in &pieces {
            first_lines.push(line + 1);
            line += memchr::memchr_iter(b'\n', piece.as_bytes()).count();
        }
        if pieces.last().is_some_and(|p| !p.ends_with('\n')) {
            line += 1;
        }
        let results: Vec<Result<Output, MotionError>> = pieces
            .par_iter()
            .zip(first_lines)
            .map(|(piece, first)| parse_piece(format, piece, first))
            .collect();
        for result in results {
            self.out.append(result?);
        }
        self.line = line;
        self.consumed += block.len();
        Ok(())
    }

    fn finish(mut self) -> Result<Trajectory, MotionError> {
        let Some(format) = self.format else {
            let expected = self.forced.map_or(
                "expected poses in the seed, TUM, KITTI or JSON format",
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
            let flips = crate::space::alignment_flips(&self.out.poses);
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
            timestamps: (format == InputFormat::Tum).then_some(out.timestamps),
            poses: out.poses,
            format,
            lines: out.lines,
            renormalised: out.renormalised,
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
                    1,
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

/// Splits text into pieces of about `size` bytes that end at line ends.
fn split_lines(text: &str, size: usize) -> Vec<&str> {
    let mut pieces = Vec::new();
    let mut rest = text;
    while rest.len() > size {
        match memchr::memchr(b'\n', &rest.as_bytes()[size..]) {
            Some(i) => {
                let (piece, tail) = rest.split_at(size + i + 1);
                pieces.push(piece);
                rest = tail;
            }
            None => break,
        }
    }
    if !rest.is_empty() {
        pieces.push(rest);
    }
    pieces
}

fn parse_piece(format: InputFormat, piece: &str, first_line: usize) -> Result<Output, MotionError> {
    let mut out = Output::default();
    for (line_no, line) in (first_line..).zip(piece.split_inclusive('\n')) {
        if let Some(row) = parse_row(line, line_no)? {
            add_row(format, &row, line, line_no, &mut out)?;
        }
    }
    Ok(out)
}

/// Turns one row of the right width into a pose (or a seed row).
fn add_row(
    format: InputFormat,
    row: &Row,
    line: &str,
    line_no: usize,
    out: &mut Output,
) -> Result<(), MotionError> {
    let v = &row.values;
    let expected = format.width().unwrap_or(0);
    if row.width != expected {
        // an extra value is pointed at; a missing one, at the line's end
        let column = if row.width > expected {
            row.starts[expected] as usize
        } else {
            line.trim_end().len()
        };
        let problem = ParseProblem::WrongWidth {
            found: row.width,
            expected,
            format,
        };
        return Err(parse_error(line_no, char_column(line, column), problem));
    }
    let lno = u32::try_from(line_no).unwrap_or(u32::MAX);
    match format {
        InputFormat::Seed => out.seed.push(SeedRow {
            values: [v[0], v[1], v[2], v[3]],
            line: lno,
            w_column: char_column(line, row.starts[3] as usize) as u32,
        }),
        InputFormat::Tum => {
            let q = [v[4], v[5], v[6], v[7]];
            let pose = make_pose(
                q,
                [v[1], v[2], v[3]],
                line_no,
                char_column(line, row.starts[4] as usize),
            )?;
            Renormalised::note(&mut out.renormalised, out.poses.len(), norm4(&q));
            out.poses.push(pose);
            out.timestamps.push(v[0]);
            out.lines.push(lno);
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
            out.poses.push(pose);
            out.lines.push(lno);
        }
        InputFormat::Json => unreachable!("JSON is not parsed by lines"),
    }
    Ok(())
}

fn norm4(q: &[f64; 4]) -> f64 {
    q.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn make_pose(q: [f64; 4], t: [f64; 3], line: usize, column: usize) -> Result<Pose, MotionError> {
    Pose::try_from_xyzw(q, t).map_err(|problem| parse_error(line, column, problem.into()))
}

/// The values of a line, or `None` for a blank or comment line.
fn parse_row(line: &str, line_no: usize) -> Result<Option<Row>, MotionError> {
    let content = match memchr::memchr(b'#', line.as_bytes()) {
        Some(i) => &line[..i],
        None => line,
    };
    let bytes = content.as_bytes();
    let mut row = Row {
        values: [0.0; 12],
        starts: [0; 13],
        width: 0,
    };
    let mut i = 0;
    while i < bytes.len() {
        if is_separator(bytes[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i < bytes.len() && !is_separator(bytes[i]) {
            i += 1;
        }
        let field = &content[start..i];
        if row.width < 13 {
            row.starts[row.width] = start as u32;
        }
        let value =
            parse_number(field).map_err(|p| parse_error(line_no, char_column(line, start), p))?;
        if row.width < 12 {
            row.values[row.width] = value;
        }
        row.width += 1;
    }
    Ok((row.width > 0).then_some(row))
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
fn char_column(line: &str, offset: usize) -> usize {
    let offset = offset.min(line.len());
    match line.get(..offset) {
        Some(prefix) => prefix.chars().count() + 1,
        None => offset + 1,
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
        assert!(crate::space::alignment_flips(&t.poses).iter().all(|f| !f));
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
    fn forced_format_checks_width() {
        let e = parse_poses(b"0 0 0 1\n", Some(InputFormat::Tum))
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected 8"), "{e}");
    }
}
