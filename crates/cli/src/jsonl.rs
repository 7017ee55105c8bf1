//! JSON lines: one request per line on standard input, one answer per line on
//! standard output, in order, until the input ends (`--jsonl` of `optimise` and
//! `channel`).
//!
//! A line that fails gets `{"line": N, "error": "..."}` (N counted from 1, the
//! message naming the field) on its own output line and the stream goes on; the
//! exit status at the end says whether any line failed. Answers are written in
//! blocks while more input is already waiting (a block shared out between the
//! cores), and flushed whenever the reader would wait, so a caller that sends
//! one line and waits for its answer is served at once.

use std::io::{BufRead, BufReader, BufWriter, ErrorKind, Read, Write};

use serde::Serialize;

use crate::args::Error;

/// The error answer of one line.
#[derive(Serialize)]
struct LineError<'a> {
    line: u64,
    error: &'a str,
}

/// Most lines answered in one block (read while more input is waiting).
const BLOCK: usize = 512;

/// Answers every line of `input` into `output` with answerers made by `make`,
/// one per thread (`threads >= 1`): each answers a line with its JSON text or
/// an error message. A block of lines that are already waiting is split
/// between the threads; the answers are written in input order. Returns how
/// many lines failed; stops quietly when `output` is closed (a broken pipe).
pub fn serve<R, W, F, A>(input: R, output: W, threads: usize, make: F) -> Result<u64, Error>
where
    R: Read,
    W: Write,
    F: Fn() -> A,
    A: FnMut(&str) -> Result<String, String> + Send,
{
    let mut input = BufReader::with_capacity(1 << 16, input);
    let mut output = BufWriter::with_capacity(1 << 16, output);
    let mut answerers: Vec<A> = (0..threads.max(1)).map(|_| make()).collect();
    let mut block: Vec<String> = Vec::with_capacity(BLOCK);
    let mut answers: Vec<Result<String, String>> = Vec::with_capacity(BLOCK);
    let (mut number, mut failed) = (0u64, 0u64);
    loop {
        // Nothing buffered: the next read may wait for the caller, who may be
        // waiting for the answers so far.
        if input.buffer().is_empty() && !written(output.flush())? {
            return Ok(failed);
        }
        block.clear();
        loop {
            let mut line = String::new();
            if input.read_line(&mut line)? == 0 {
                break;
            }
            line.truncate(line.trim_end_matches(['\n', '\r']).len());
            block.push(line);
            if block.len() == BLOCK || input.buffer().is_empty() {
                break;
            }
        }
        if block.is_empty() {
            break;
        }
        answer_block(&block, &mut answerers, &mut answers);
        for answer in answers.drain(..) {
            number += 1;
            let text = match answer {
                Ok(json) => json,
                Err(message) => {
                    failed += 1;
                    serde_json::to_string(&LineError {
                        line: number,
                        error: &message,
                    })?
                }
            };
            let write = output
                .write_all(text.as_bytes())
                .and_then(|()| output.write_all(b"\n"));
            if !written(write)? {
                return Ok(failed);
            }
        }
    }
    written(output.flush())?;
    Ok(failed)
}

/// The answers to `block`, in order, into `answers`: split into one
/// contiguous share per answerer, each on its own thread (a short block on
/// this one).
fn answer_block<A>(block: &[String], answerers: &mut [A], answers: &mut Vec<Result<String, String>>)
where
    A: FnMut(&str) -> Result<String, String> + Send,
{
    if block.len() < 2 * answerers.len() || answerers.len() == 1 {
        let answer = &mut answerers[0];
        answers.extend(block.iter().map(|line| answer(line)));
        return;
    }
    let share = block.len().div_ceil(answerers.len());
    let parts: Vec<Vec<Result<String, String>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = block
            .chunks(share)
            .zip(answerers.iter_mut())
            .map(|(lines, answer)| {
                scope.spawn(move || lines.iter().map(|line| answer(line)).collect::<Vec<_>>())
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec![Err("internal: a worker panicked".into())])
            })
            .collect()
    });
    for part in parts {
        answers.extend(part);
    }
}

/// `Ok(true)` if the write succeeded, `Ok(false)` if the reader has gone (a
/// closed pipe), else the error.
fn written(result: std::io::Result<()>) -> Result<bool, Error> {
    match result {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// Serves standard input to standard output with answerers made by `make`,
/// one per core; an error at the end if any line failed.
pub fn serve_stdio<F, A>(make: F) -> Result<(), Error>
where
    F: Fn() -> A,
    A: FnMut(&str) -> Result<String, String> + Send,
{
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let failed = serve(
        std::io::stdin().lock(),
        std::io::stdout().lock(),
        threads,
        make,
    )?;
    if failed > 0 {
        return Err(format!("{failed} line(s) failed (their answers name the line)").into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every line gets one answer in order; failures name their line and are
    /// counted; a blank line is a line.
    #[test]
    fn answers_every_line_in_order() {
        let input = "1\nx\n3\n\n5";
        let mut out = Vec::new();
        let failed = serve(input.as_bytes(), &mut out, 1, || {
            |line: &str| {
                line.parse::<u32>()
                    .map(|n| (n * 10).to_string())
                    .map_err(|e| format!("`{line}`: {e}"))
            }
        })
        .unwrap();
        assert_eq!(failed, 2);
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 5);
        assert_eq!(lines[0], "10");
        assert!(
            lines[1].starts_with(r#"{"line":2,"error":"`x`:"#),
            "{}",
            lines[1]
        );
        assert_eq!(lines[2], "30");
        assert!(lines[3].starts_with(r#"{"line":4,"#), "{}", lines[3]);
        assert_eq!(lines[4], "50");
    }

    /// Blocks shared between threads give the answers one thread gives, in
    /// order, failures included.
    #[test]
    fn threads_keep_the_order() {
        let input: String = (0..5000)
            .map(|i| {
                if i % 7 == 3 {
                    "bad\n".to_string()
                } else {
                    format!("{i}\n")
                }
            })
            .collect();
        let run = |threads| {
            let mut out = Vec::new();
            let failed = serve(input.as_bytes(), &mut out, threads, || {
                |line: &str| {
                    line.parse::<u64>()
                        .map(|n| (n * n).to_string())
                        .map_err(|e| e.to_string())
                }
            })
            .unwrap();
            (failed, String::from_utf8(out).unwrap())
        };
        let (one_failed, one) = run(1);
        let (two_failed, two) = run(2);
        assert_eq!(one_failed, (0..5000).filter(|i| i % 7 == 3).count() as u64);
        assert_eq!((two_failed, &two), (one_failed, &one));
        assert_eq!(two.lines().nth(4999), Some("24990001"));
        assert!(two.lines().nth(3).unwrap().contains(r#""line":4"#));
    }
}
