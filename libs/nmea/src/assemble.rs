//! Multi-part messages from their fragments.
//!
//! Fragments are grouped by talker, `VDM`/`VDO`, radio channel and sequential message id, so
//! the fragments of two messages sent at once (one on each channel, or two ids on one channel,
//! as a receiver with two radios writes them) interleave freely. A group that waits longer than
//! the timeout, or for which a new first fragment arrives, is abandoned (its fragments counted).

use crate::sentence::Sentence;

/// How long the rest of a multi-part message may take \[ns\]: AIS sends the fragments of one
/// message in consecutive slots, so a few seconds is generous.
pub const FRAGMENT_TIMEOUT_NS: u64 = 10_000_000_000;

/// At most this many messages are assembled at once (2 channels x 10 ids x VDM/VDO is 40);
/// past it the oldest is abandoned, so memory stays bounded on any input.
pub const MAX_PENDING_MESSAGES: usize = 64;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Key {
    talker: [u8; 2],
    own_ship: bool,
    channel: u8,
    sequence_id: Option<u8>,
}

#[derive(Debug)]
struct Group {
    key: Key,
    count: u8,
    next: u8,
    payload: Vec<u8>,
    started_ns: u64,
}

/// A complete message: its armoured payload with the fill bits of its last fragment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawMessage {
    /// From `!..VDO`: the own ship's transponder.
    pub own_ship: bool,
    /// Radio channel (0 when not given).
    pub channel: u8,
    /// The fragments it came in.
    pub fragments: u8,
    /// The armoured payload, fragments concatenated.
    pub payload: Vec<u8>,
    /// Fill bits at the end of the payload.
    pub fill_bits: u8,
}

/// What a sentence did to the assembly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Assembled {
    /// A message is complete (a single-part sentence, or the last fragment of a set).
    Complete(RawMessage),
    /// A fragment was stored; the message needs more.
    Pending,
    /// A fragment that fits no message being assembled (its predecessors were never seen, or
    /// it repeats or skips a number): dropped.
    OutOfSequence,
}

/// Assembles messages from sentences; see the module docs.
#[derive(Debug, Default)]
pub struct Assembler {
    groups: Vec<Group>,
    abandoned: u64,
}

impl Assembler {
    /// An assembler with nothing pending.
    pub fn new() -> Self {
        Self::default()
    }

    /// Fragments of messages given up so far (a new first fragment with the same id, the
    /// timeout, or the bound on pending messages).
    pub fn abandoned_fragments(&self) -> u64 {
        self.abandoned
    }

    /// Fragments stored for messages not yet complete.
    pub fn pending_fragments(&self) -> u64 {
        self.groups.iter().map(|g| u64::from(g.next - 1)).sum()
    }

    fn abandon(&mut self, i: usize) {
        let g = self.groups.swap_remove(i);
        self.abandoned += u64::from(g.next - 1);
    }

    /// Feeds one sentence received at `t_ns`.
    pub fn push(&mut self, s: &Sentence<'_>, t_ns: u64) -> Assembled {
        // Expire what has waited too long (time may also jump back: a restarted log).
        let mut i = 0;
        while i < self.groups.len() {
            let age = t_ns.abs_diff(self.groups[i].started_ns);
            if age > FRAGMENT_TIMEOUT_NS {
                self.abandon(i);
            } else {
                i += 1;
            }
        }
        if s.fragment_count == 1 {
            return Assembled::Complete(RawMessage {
                own_ship: s.own_ship,
                channel: s.channel,
                fragments: 1,
                payload: s.payload.to_vec(),
                fill_bits: s.fill_bits,
            });
        }
        let key = Key {
            talker: s.talker,
            own_ship: s.own_ship,
            channel: s.channel,
            sequence_id: s.sequence_id,
        };
        let found = self.groups.iter().position(|g| g.key == key);
        if s.fragment_number == 1 {
            if let Some(i) = found {
                self.abandon(i);
            }
            if self.groups.len() >= MAX_PENDING_MESSAGES {
                let oldest = (0..self.groups.len())
                    .min_by_key(|i| self.groups[*i].started_ns)
                    .unwrap_or(0);
                self.abandon(oldest);
            }
            self.groups.push(Group {
                key,
                count: s.fragment_count,
                next: 2,
                payload: s.payload.to_vec(),
                started_ns: t_ns,
            });
            return Assembled::Pending;
        }
        let Some(i) = found else {
            return Assembled::OutOfSequence;
        };
        let g = &mut self.groups[i];
        if g.count != s.fragment_count || g.next != s.fragment_number {
            return Assembled::OutOfSequence;
        }
        g.payload.extend_from_slice(s.payload);
        g.next += 1;
        if s.fragment_number < s.fragment_count {
            return Assembled::Pending;
        }
        let g = self.groups.swap_remove(i);
        Assembled::Complete(RawMessage {
            own_ship: s.own_ship,
            channel: s.channel,
            fragments: g.count,
            payload: g.payload,
            fill_bits: s.fill_bits,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sentence::parse;

    fn push(a: &mut Assembler, line: &str) -> Assembled {
        // Test lines without a valid checksum: build the sentence directly.
        let s = parse(line.as_bytes()).unwrap_or_else(|e| panic!("{line}: {e}"));
        a.push(&s, 0)
    }

    fn line(body: &str) -> String {
        let sum = body.bytes().fold(0u8, |a, b| a ^ b);
        format!("!{body}*{sum:02X}")
    }

    #[test]
    fn interleaved_fragments_of_two_channels_and_two_ids_all_complete() {
        let mut a = Assembler::new();
        let parts = [
            "AIVDM,2,1,1,A,aaaa,0",
            "AIVDM,2,1,1,B,bbbb,0",
            "AIVDM,3,1,2,A,cccc,0",
            "AIVDM,2,2,1,B,BBBB,2",
            "AIVDM,3,2,2,A,CCCC,0",
            "AIVDM,2,2,1,A,AAAA,0",
            "AIVDM,3,3,2,A,cc,4",
        ];
        let mut done = Vec::new();
        for p in parts {
            if let Assembled::Complete(m) = push(&mut a, &line(p)) {
                done.push((
                    m.channel,
                    String::from_utf8(m.payload).unwrap(),
                    m.fill_bits,
                ));
            }
        }
        assert_eq!(
            done,
            vec![
                (b'B', "bbbbBBBB".to_string(), 2),
                (b'A', "aaaaAAAA".to_string(), 0),
                (b'A', "ccccCCCCcc".to_string(), 4),
            ]
        );
        assert_eq!((a.pending_fragments(), a.abandoned_fragments()), (0, 0));
    }

    #[test]
    fn lone_and_misordered_fragments_are_abandoned_or_refused() {
        let mut a = Assembler::new();
        assert_eq!(
            push(&mut a, &line("AIVDM,2,2,7,A,xx,0")),
            Assembled::OutOfSequence
        );
        assert_eq!(
            push(&mut a, &line("AIVDM,2,1,7,A,aa,0")),
            Assembled::Pending
        );
        // The same id again before the second part: the first is given up.
        assert_eq!(
            push(&mut a, &line("AIVDM,2,1,7,A,bb,0")),
            Assembled::Pending
        );
        assert_eq!(a.abandoned_fragments(), 1);
        // A part of another count does not fit.
        assert_eq!(
            push(&mut a, &line("AIVDM,3,2,7,A,cc,0")),
            Assembled::OutOfSequence
        );
        assert_eq!(a.pending_fragments(), 1);
        // Too late: the timeout gives it up at the next sentence.
        let single = line("AIVDM,1,1,,A,dd,0");
        let s = parse(single.as_bytes()).unwrap();
        assert!(matches!(
            a.push(&s, FRAGMENT_TIMEOUT_NS + 1),
            Assembled::Complete(_)
        ));
        assert_eq!((a.pending_fragments(), a.abandoned_fragments()), (0, 2));
    }
}
