//! Any bytes, in any pieces, through the radio link's frame decoder: it never
//! panics, holds at most one frame's worth, and every frame it yields encodes back
//! to bytes that were in the input.
#![no_main]
use libfuzzer_sys::fuzz_target;
use shipland_link::codec::{Decoder, MAX_FRAME};

fuzz_target!(|data: &[u8]| {
    let Some((&split, bytes)) = data.split_first() else { return };
    let mut d = Decoder::new();
    for piece in bytes.chunks(split as usize + 1) {
        d.push(piece, &mut |f| {
            let enc = f.encode().expect("a decoded frame encodes");
            assert!(bytes.windows(enc.len()).any(|w| w == enc.as_slice()));
        });
        assert!(d.pending() < MAX_FRAME);
    }
});
