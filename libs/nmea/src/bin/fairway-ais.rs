//! `fairway-ais decode FILE [--json]`: what an NMEA log holds, message by message, and a
//! summary (messages per type, distinct MMSIs, malformed lines by reason).
//!
//! Exit 0 when the file was read (malformed lines are counted, not errors), 2 when it cannot be.

use clap::{Parser, Subcommand};
use fairway_nmea::message::{type_name, Body, Position, Static};
use fairway_nmea::{AisDecoder, DecodeStats, Decoded};
use serde::Serialize;
use std::collections::BTreeSet;
use std::io::Read;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "fairway-ais",
    about = "Decode AIS (NMEA 0183 AIVDM/AIVDO) logs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print every message a log holds, then a summary.
    Decode {
        /// The log: one sentence per line, other NMEA sentences and tag blocks allowed; `-` reads
        /// standard input.
        file: PathBuf,
        /// One JSON document: `messages` (each with its line number) and `summary`.
        #[arg(long)]
        json: bool,
        /// Only the summary.
        #[arg(long)]
        summary: bool,
    },
}

#[derive(Serialize)]
struct Line<'a> {
    line: usize,
    #[serde(flatten)]
    decoded: &'a Decoded,
}

#[derive(Serialize)]
struct Summary<'a> {
    file: String,
    /// Distinct MMSIs of all decoded messages (own ship included).
    distinct_mmsi: usize,
    /// Distinct MMSIs with a valid position.
    distinct_mmsi_with_position: usize,
    /// Fragments still waiting for the rest at the end of the log.
    pending_fragments: u64,
    /// The UTM zone positions were checked against (of the first valid position).
    utm_zone: Option<String>,
    stats: &'a DecodeStats,
}

fn opt<T: std::fmt::Display>(v: Option<T>, unit: &str) -> String {
    v.map_or_else(|| "n/a".to_string(), |v| format!("{v}{unit}"))
}

fn position_text(p: &Position) -> String {
    format!(
        "lat {} lon {} sog {} cog {} hdg {}",
        opt(p.lat_deg.map(|v| format!("{v:.5}")), ""),
        opt(p.lon_deg.map(|v| format!("{v:.5}")), ""),
        opt(p.sog_kn, " kn"),
        opt(p.cog_deg, " deg"),
        opt(p.heading_deg, " deg"),
    )
}

fn static_text(s: &Static) -> String {
    let mut out = Vec::new();
    if let Some(part) = s.part {
        out.push(format!("part {part}"));
    }
    if let Some(n) = &s.name {
        out.push(format!("name {n:?}"));
    }
    if let Some(c) = &s.call_sign {
        out.push(format!("call sign {c:?}"));
    }
    if let Some(t) = s.ship_type {
        out.push(format!("ship type {t}"));
    }
    if let Some(l) = s.length_m() {
        out.push(format!("length {l} m"));
    }
    out.join(" ")
}

fn text(line: usize, d: &Decoded) -> String {
    let m = &d.message;
    let what = match &m.body {
        Body::Position(p) => position_text(p),
        Body::Static(s) => static_text(s),
        Body::PositionAndStatic {
            position,
            static_data,
        } => format!("{} {}", position_text(position), static_text(static_data)),
        Body::NotDecoded => String::new(),
    };
    format!(
        "{line:>6} {} type {:>2} {:<34} MMSI {:>9} ch {:<1} {what}",
        if d.own_ship { "VDO" } else { "VDM" },
        m.message_type,
        type_name(m.message_type),
        m.mmsi,
        d.channel,
    )
}

fn read(file: &PathBuf) -> Result<Vec<u8>, String> {
    if file.as_os_str() == "-" {
        let mut buf = Vec::new();
        std::io::stdin()
            .read_to_end(&mut buf)
            .map_err(|e| format!("standard input: {e}"))?;
        return Ok(buf);
    }
    std::fs::read(file).map_err(|e| format!("{}: {e}", file.display()))
}

fn main() {
    let Cli {
        command:
            Command::Decode {
                file,
                json,
                summary,
            },
    } = Cli::parse();
    let bytes = read(&file).unwrap_or_else(|e| {
        eprintln!("fairway-ais: {e}");
        std::process::exit(2)
    });
    let mut dec = AisDecoder::auto_zone();
    let mut messages = Vec::new();
    let (mut mmsi, mut with_position) = (BTreeSet::new(), BTreeSet::new());
    for (i, line) in bytes.split(|b| *b == b'\n').enumerate() {
        // Lines carry no time of reception: one per 100 ms keeps the fragment timeout apart
        // from the log's order.
        let before = dec.stats().positions;
        let Some(d) = dec.decode_message(line, i as u64 * 100_000_000) else {
            continue;
        };
        mmsi.insert(d.message.mmsi);
        if dec.stats().positions > before {
            with_position.insert(d.message.mmsi);
        }
        if !json && !summary {
            println!("{}", text(i + 1, &d));
        }
        if json && !summary {
            messages.push((i + 1, d));
        }
    }
    // The last line of a file ends with '\n': the empty rest is no line of the log.
    let mut stats = dec.stats();
    if bytes.ends_with(b"\n") {
        stats.lines -= 1;
        stats.blank_or_comment -= 1;
    }
    let s = Summary {
        file: file.display().to_string(),
        distinct_mmsi: mmsi.len(),
        distinct_mmsi_with_position: with_position.len(),
        pending_fragments: dec.pending_fragments(),
        utm_zone: dec
            .zone()
            .map(|z| format!("{}{}", z.zone, if z.north { "N" } else { "S" })),
        stats: &stats,
    };
    if json {
        let lines: Vec<Line<'_>> = messages
            .iter()
            .map(|(line, decoded)| Line {
                line: *line,
                decoded,
            })
            .collect();
        let doc = serde_json::json!({ "messages": lines, "summary": s });
        println!("{doc}");
        return;
    }
    let m = &stats.malformed;
    println!(
        "{}: {} lines, {} AIS sentences, {} messages ({} multi-part), {} distinct MMSIs ({} with a position)",
        s.file, stats.lines, stats.ais_sentences, stats.messages, stats.multipart_messages, s.distinct_mmsi, s.distinct_mmsi_with_position
    );
    let by_type: Vec<String> = stats
        .messages_by_type
        .iter()
        .map(|(t, n)| format!("{t}: {n}"))
        .collect();
    println!("  by type: {}", by_type.join(", "));
    println!(
        "  positions {} (long range {}, own ship {}, not available {}, outside the zone {}), static {}, other {}",
        stats.positions, stats.long_range_positions, stats.own_ship_positions, stats.no_position, stats.outside_zone, stats.static_reports, stats.other_messages
    );
    println!(
        "  malformed {}: checksum {}, syntax {}, fragment sequence {}, payload {}, position out of range {}; fragments abandoned {}, pending {}",
        m.total(), m.checksum, m.syntax, m.fragment_sequence, m.payload, m.position_out_of_range, stats.abandoned_fragments, s.pending_fragments
    );
    println!(
        "  not AIS {}, blank or comment {}",
        stats.not_ais, stats.blank_or_comment
    );
}
