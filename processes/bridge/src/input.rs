//! The bridge's input side: one reader thread per source turning lines into stamped
//! [`Event`]s on a channel. Sources: NMEA over UDP (bind a port) or TCP (connect), or gpsd's
//! JSON protocol (connect, `?WATCH={"enable":true,"json":true}`, TPV / ATT / AIS reports).

use crate::bridge::{inputs_of, Input};
use crate::nmea0183::{parse, Frame, NmeaCounters};
use fairway_transport::mono_now_ns;
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::Arc;
use std::time::Duration;

/// Where the own-ship data comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// NMEA 0183 datagrams to this local address (`udp://127.0.0.1:10110`).
    Udp(SocketAddr),
    /// NMEA 0183 lines from a TCP server (`tcp://HOST:PORT`).
    Tcp(SocketAddr),
    /// gpsd JSON (`gpsd://127.0.0.1:2947`).
    Gpsd(SocketAddr),
}

impl std::str::FromStr for Source {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (scheme, addr) = s.split_once("://").ok_or_else(|| {
            format!("{s:?}: expected udp://ADDR:PORT, tcp://ADDR:PORT or gpsd://ADDR:PORT")
        })?;
        let addr: SocketAddr = addr
            .parse()
            .map_err(|e| format!("{s:?}: address: {e} (expected e.g. 127.0.0.1:10110)"))?;
        match scheme {
            "udp" => Ok(Self::Udp(addr)),
            "tcp" => Ok(Self::Tcp(addr)),
            "gpsd" => Ok(Self::Gpsd(addr)),
            other => Err(format!(
                "{s:?}: unknown scheme {other:?} (udp, tcp or gpsd)"
            )),
        }
    }
}

/// What a reader hands the main loop, stamped on arrival (CLOCK_MONOTONIC ns).
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// An own-ship input.
    Input(Input, u64),
    /// An AIS line (`!AIVDM` / `!AIVDO` from NMEA, or a gpsd AIS report as JSON text): the
    /// hook for forwarding to tracking once the AIS decoder is a library.
    Ais(String, u64),
    /// What the reader's lines held since its last report (accepted and rejected).
    Counts(NmeaCounters),
}

/// Parses one NMEA line into events; returns the outcome for counting.
fn nmea_line(line: &[u8], now_ns: u64, tx: &Sender<Event>, counters: &mut NmeaCounters) {
    let r = parse(line);
    counters.record(&r);
    match &r {
        Ok(Frame::Ais(text)) => {
            let _ = tx.send(Event::Ais((*text).to_string(), now_ns));
        }
        Ok(f) => {
            for i in inputs_of(f) {
                let _ = tx.send(Event::Input(i, now_ns));
            }
        }
        Err(e) => tracing::debug!("skipped a line: {e}"),
    }
}

/// The events of one gpsd JSON report.
pub fn gpsd_events(line: &str, now_ns: u64) -> Result<Vec<Event>, String> {
    let v: serde_json::Value = serde_json::from_str(line).map_err(|e| e.to_string())?;
    let num = |k: &str| {
        v.get(k)
            .and_then(serde_json::Value::as_f64)
            .filter(|x| x.is_finite())
    };
    let mut out = Vec::new();
    match v.get("class").and_then(serde_json::Value::as_str) {
        Some("TPV") => {
            let mode = num("mode").unwrap_or(0.0);
            out.push(Event::Input(
                Input::Fix {
                    lat_deg: num("lat").filter(|l| l.abs() <= 90.0),
                    lon_deg: num("lon").filter(|l| l.abs() <= 180.0),
                    valid: mode >= 2.0,
                },
                now_ns,
            ));
            if let (Some(track), Some(speed), true) = (num("track"), num("speed"), mode >= 2.0) {
                if (0.0..=360.0).contains(&track) && speed >= 0.0 {
                    out.push(Event::Input(
                        Input::CourseSpeed {
                            cog_deg: track,
                            sog_mps: speed,
                        },
                        now_ns,
                    ));
                }
            }
        }
        Some("ATT") => {
            if let Some(h) = num("heading").filter(|h| (0.0..=360.0).contains(h)) {
                out.push(Event::Input(Input::Heading(h), now_ns));
            }
        }
        Some("AIS") => out.push(Event::Ais(line.to_string(), now_ns)),
        _ => {}
    }
    Ok(out)
}

/// Starts the reader of `source`; it ends when `stop` is set or the channel closes.
///
/// # Errors
/// The socket could not be opened.
pub fn spawn(source: Source, tx: Sender<Event>, stop: Arc<AtomicBool>) -> std::io::Result<()> {
    const SLICE: Duration = Duration::from_millis(200);
    match source {
        Source::Udp(addr) => {
            let sock = UdpSocket::bind(addr)?;
            sock.set_read_timeout(Some(SLICE))?;
            std::thread::spawn(move || {
                let mut buf = [0u8; 4096];
                let mut c = NmeaCounters::default();
                while !stop.load(Ordering::Relaxed) {
                    let Ok(n) = sock.recv(&mut buf) else { continue };
                    let now = mono_now_ns();
                    for line in buf[..n].split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
                        nmea_line(line, now, &tx, &mut c);
                    }
                    if tx.send(Event::Counts(std::mem::take(&mut c))).is_err() {
                        break;
                    }
                }
            });
        }
        Source::Tcp(addr) | Source::Gpsd(addr) => {
            let gpsd = matches!(source, Source::Gpsd(_));
            let mut stream = TcpStream::connect_timeout(&addr, Duration::from_secs(5))?;
            stream.set_read_timeout(Some(SLICE))?;
            if gpsd {
                stream.write_all(b"?WATCH={\"enable\":true,\"json\":true};\n")?;
            }
            std::thread::spawn(move || {
                let mut reader = BufReader::new(stream);
                let mut line = Vec::new();
                let mut c = NmeaCounters::default();
                while !stop.load(Ordering::Relaxed) {
                    match reader.read_until(b'\n', &mut line) {
                        Ok(0) => {
                            tracing::warn!("{addr}: connection closed");
                            break;
                        }
                        Ok(_) if line.ends_with(b"\n") => {}
                        // A timeout mid-line keeps the partial line for the next read.
                        Ok(_) | Err(_) => continue,
                    }
                    let now = mono_now_ns();
                    if gpsd {
                        match gpsd_events(&String::from_utf8_lossy(&line), now) {
                            Ok(events) => {
                                for e in events {
                                    let _ = tx.send(e);
                                }
                            }
                            Err(_) => c.junk += 1,
                        }
                    } else {
                        nmea_line(&line, now, &tx, &mut c);
                    }
                    line.clear();
                    if tx.send(Event::Counts(std::mem::take(&mut c))).is_err() {
                        break;
                    }
                }
            });
        }
    }
    Ok(())
}
