//! JSON lines: one request per line on standard input, one answer per line on
//! standard output, in order, until the input ends (`--jsonl` of `optimise` and
//! `channel`).
//!
//! A line that fails gets `{"line": N, "error": "..."}` (N counted from 1, the
//! message naming the field) on its own output line and the stream goes on; the
//! exit status at the end says whether any line failed. Lines are dealt out
//! to one worker per core in turn and their answers collected in the same
//! turn, so they come out in input order; output is flushed whenever the
//! next answer is not ready yet, so a caller that sends one line and waits
//! for its answer is served at once.

use std::io::{BufRead, BufReader, BufWriter, ErrorKind, Read, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, sync_channel};

use serde::Serialize;

use crate::args::Error;

/// The error answer of one line.
#[derive(Serialize)]
struct LineError<'a> {
    line: u64,
    error: &'a str,
}

/// Batches of lines (and of answers) queued per worker: enough to keep every
/// core busy, few enough to bound the memory a fast producer can fill.
const QUEUE: usize = 8;

/// Most lines handed to a worker at once.
const BATCH: usize = 16;

/// Answers every line of `input` into `output` with answerers made by `make`,
/// one per worker thread (`threads >= 1`): each answers a line with its JSON
/// text or an error message. This thread reads the lines and deals them out
/// to the workers in turn, in batches of what is already buffered; a writer
/// thread collects the answers in the same turn, so they come out in input
/// order, and flushes whenever the next answer is not ready yet. Returns how
/// many lines failed; stops quietly when `output` is closed (a broken pipe).
/// A panicking answerer answers its line with an error and is made anew.
pub fn serve<R, W, F, A>(input: R, output: W, threads: usize, make: F) -> Result<u64, Error>
where
    R: Read,
    W: Write + Send,
    F: Fn() -> A + Sync,
    A: FnMut(&str) -> Result<String, String>,
{
    let threads = threads.max(1);
    let mut input = BufReader::with_capacity(1 << 16, input);
    std::thread::scope(|scope| {
        let (lines, answers): (Vec<_>, Vec<_>) = (0..threads)
            .map(|_| {
                let (line_tx, line_rx) = sync_channel::<Vec<String>>(QUEUE);
                let (answer_tx, answer_rx) = sync_channel::<Vec<Result<String, String>>>(QUEUE);
                let make = &make;
                scope.spawn(move || work(make, line_rx, answer_tx));
                (line_tx, answer_rx)
            })
            .unzip();
        let writer = scope.spawn(move || write_answers(output, answers));
        let mut read = Ok(());
        let mut turns = (0..threads).cycle();
        let (mut ended, mut typical) = (false, 0);
        while !ended {
            // A batch: the lines already buffered (up to `BATCH`), so that a
            // fast producer costs one hand-over per batch, and a caller that
            // sends one line and waits is answered at once.
            let mut batch = Vec::with_capacity(BATCH);
            loop {
                // Sized like the previous line: one allocation per line.
                let mut line = String::with_capacity(typical);
                match input.read_line(&mut line) {
                    Ok(0) => ended = true,
                    Ok(_) => {
                        typical = line.len().next_power_of_two();
                        line.truncate(line.trim_end_matches(['\n', '\r']).len());
                        batch.push(line);
                    }
                    Err(e) => {
                        read = Err(e);
                        ended = true;
                    }
                }
                if ended || batch.len() == BATCH || input.buffer().is_empty() {
                    break;
                }
            }
            if batch.is_empty() {
                break;
            }
            let turn = turns.next().expect("an endless cycle");
            if lines[turn].send(batch).is_err() {
                // The writer has stopped (the output is closed).
                break;
            }
        }
        drop(lines);
        let failed = writer.join().unwrap_or_else(|_| {
            Err(std::io::Error::other(
                "internal: the answer writer panicked",
            ))
        })?;
        read?;
        Ok(failed)
    })
}

/// One worker: answers its batches of lines in order until they end or
/// nobody listens.
fn work<F, A>(
    make: &F,
    batches: Receiver<Vec<String>>,
    answers: SyncSender<Vec<Result<String, String>>>,
) where
    F: Fn() -> A,
    A: FnMut(&str) -> Result<String, String>,
{
    let mut answer = make();
    for batch in batches {
        let results = batch
            .iter()
            .map(
                |line| match catch_unwind(AssertUnwindSafe(|| answer(line))) {
                    Ok(result) => result,
                    Err(_) => {
                        answer = make();
                        Err("internal: the answerer panicked on this line".to_string())
                    }
                },
            )
            .collect();
        if answers.send(results).is_err() {
            return;
        }
    }
}

/// Writes the workers' batches of answers in turn, numbering the lines;
/// returns how many answers were errors. Stops quietly when the output is
/// closed.
fn write_answers<W: Write>(
    output: W,
    answers: Vec<Receiver<Vec<Result<String, String>>>>,
) -> std::io::Result<u64> {
    let mut output = BufWriter::with_capacity(1 << 16, output);
    let (mut number, mut failed) = (0u64, 0u64);
    for turn in (0..answers.len()).cycle() {
        let batch = match answers[turn].try_recv() {
            Ok(batch) => batch,
            Err(TryRecvError::Empty) => {
                // The caller may be waiting for the answers so far.
                if !written(output.flush())? {
                    return Ok(failed);
                }
                match answers[turn].recv() {
                    Ok(batch) => batch,
                    Err(_) => break,
                }
            }
            Err(TryRecvError::Disconnected) => break,
        };
        for answer in batch {
            number += 1;
            let text = match answer {
                Ok(json) => json,
                Err(message) => {
                    failed += 1;
                    serde_json::to_string(&LineError {
                        line: number,
                        error: &message,
                    })
                    .map_err(std::io::Error::other)?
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

/// `Ok(true)` if the write succeeded, `Ok(false)` if the reader has gone (a
/// closed pipe), else the error.
fn written(result: std::io::Result<()>) -> std::io::Result<bool> {
    match result {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(false),
        Err(e) => Err(e),
    }
}

/// Serves standard input to standard output with answerers made by `make`,
/// one per core; an error at the end if any line failed.
pub fn serve_stdio<F, A>(make: F) -> Result<(), Error>
where
    F: Fn() -> A + Sync,
    A: FnMut(&str) -> Result<String, String>,
{
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let failed = serve(std::io::stdin(), std::io::stdout(), threads, make)?;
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

    /// An answerer that panics answers that line with an error; a fresh one
    /// answers the rest, in order, on any number of threads.
    #[test]
    fn a_panicking_answerer_fails_only_its_line() {
        let input: String = (0..300).map(|i| format!("{i}\n")).collect();
        for threads in [1, 2, 3] {
            let mut out = Vec::new();
            let failed = serve(input.as_bytes(), &mut out, threads, || {
                |line: &str| {
                    assert!(line != "7" && line != "150", "boom");
                    Ok(line.to_string())
                }
            })
            .unwrap();
            assert_eq!(failed, 2);
            let text = String::from_utf8(out).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            assert_eq!(lines.len(), 300);
            assert!(
                lines[7].starts_with(r#"{"line":8,"error":"internal"#),
                "{}",
                lines[7]
            );
            assert!(lines[150].starts_with(r#"{"line":151,"#), "{}", lines[150]);
            assert_eq!(lines[299], "299");
            assert_eq!(lines[8], "8");
        }
    }

    /// Batches dealt out between threads give the answers one thread gives,
    /// in order, failures included.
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
