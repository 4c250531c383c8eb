//! What both ends of the link keep: the decoder, the sequence numbers, the counts.

use serde::{Deserialize, Serialize};
use shipland_framework::component::FinishCtx;

use crate::codec::{Decoder, Frame};

/// One end's bookkeeping, in its saved state.
#[derive(Serialize, Deserialize, Clone, Debug, Default)]
pub(crate) struct End {
    decoder: Decoder,
    /// Sequence number of the next frame sent.
    next_seq: u16,
    /// Sequence number of the peer's last frame taken.
    last_rx_seq: Option<u16>,
    /// Frames sent.
    sent: u64,
    /// Frames for this end, decoded and used.
    received: u64,
    /// Frames for another node, ignored.
    not_ours: u64,
    /// Frames of the peer missing from its sequence.
    sequence_gaps: u64,
    /// Frames older than what was held.
    stale: u64,
    /// Frames whose payload did not fit their stream.
    bad_payload: u64,
}

/// Who an end is: its address, its peer's, and the stream it takes.
pub(crate) struct Addressing {
    pub me: u16,
    pub peer: u16,
    pub takes: u8,
}

impl End {
    /// A frame of `stream` from `a.me` to `a.peer` with `payload`, numbered next.
    pub fn frame(&self, a: &Addressing, stream: u8, payload: Vec<u8>) -> Frame {
        Frame {
            dest: a.peer,
            source: a.me,
            sequence: self.next_seq,
            ack: self.last_rx_seq.unwrap_or(0),
            stream,
            flags: 0,
            payload,
        }
    }

    /// The frame of this step went out.
    pub fn sent(&mut self) {
        self.next_seq = self.next_seq.wrapping_add(1);
        self.sent += 1;
    }

    /// Decodes `bytes` and gives the payloads of the frames for this end, from its
    /// peer, of the stream it takes, each through `take` (false: stale).
    pub fn receive(&mut self, a: &Addressing, bytes: &[u8], take: &mut dyn FnMut(&[u8]) -> Taken) {
        if bytes.is_empty() {
            return;
        }
        let mut frames = Vec::new();
        self.decoder.push(bytes, &mut |f| frames.push(f));
        for f in frames {
            if f.dest != a.me || f.source != a.peer || f.stream != a.takes {
                self.not_ours += 1;
                continue;
            }
            // Frames missing between two sequence numbers (wrapping).
            if let Some(l) = self.last_rx_seq {
                self.sequence_gaps += f.sequence.wrapping_sub(l).wrapping_sub(1) as u64 % 0x8000;
            }
            self.last_rx_seq = Some(f.sequence);
            match take(&f.payload) {
                Taken::Used => self.received += 1,
                Taken::Stale => self.stale += 1,
                Taken::BadPayload => self.bad_payload += 1,
            }
        }
    }

    /// The end's figures, into `summary.json`.
    pub fn report(&self, ctx: &mut FinishCtx<'_>) {
        ctx.report("frames_sent", self.sent);
        ctx.report("frames_received", self.received);
        ctx.report("frames_not_ours", self.not_ours);
        ctx.report("sequence_gaps", self.sequence_gaps);
        ctx.report("frames_stale", self.stale);
        ctx.report("bad_payload", self.bad_payload);
        let d = &self.decoder.stats;
        ctx.report("bad_header", d.bad_header);
        ctx.report("bad_crc", d.bad_crc);
        ctx.report("resyncs", d.resyncs);
        ctx.report("garbage_bytes", d.garbage_bytes);
    }
}

/// What an end made of a payload.
pub(crate) enum Taken {
    Used,
    Stale,
    BadPayload,
}
