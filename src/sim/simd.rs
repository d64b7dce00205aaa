//! The crate's only `unsafe` code: the SIMD compare of the guidance's
//! due-step scan and the prefetch hint, each with its safety argument, and
//! the test that the SIMD compare matches the plain byte scan. Everything
//! else in the crate is `#![deny(unsafe_code)]`; on targets other than
//! x86_64 both fall back to safe code.

use super::components::DUE_NEVER;

/// The due steps compared at once by [`super::guide::guide_uavs`]'s scan.
pub(crate) const DUE_BLOCK: usize = 16;

/// Bit `j` set when `block[j] <= now` (at most [`DUE_BLOCK`] entries). On
/// x86_64 a full block is one SSE2 compare and byte mask (SSE2 is part of
/// that target's baseline): 100 fewer instructions per UAV-step in the
/// 10 000-UAV crossing than the byte-by-byte scan, which the compiler did
/// not vectorise (a fixed-length fold took 100 more).
#[inline]
pub(crate) fn due_mask(block: &[u8], now: u8) -> u32 {
    #[cfg(target_arch = "x86_64")]
    if block.len() < DUE_BLOCK {
        // the last, shorter block padded with steps never due (30 fewer
        // instructions per UAV-step in the crossing than byte by byte)
        let mut full = [DUE_NEVER; DUE_BLOCK];
        full[..block.len()].copy_from_slice(block);
        return due_mask(&full, now) & ((1 << block.len()) - 1);
    }
    #[cfg(target_arch = "x86_64")]
    if let Ok(full) = <&[u8; DUE_BLOCK]>::try_from(block) {
        use std::arch::x86_64::{
            _mm_cmpeq_epi8, _mm_loadu_si128, _mm_max_epu8, _mm_movemask_epi8, _mm_set1_epi8,
        };
        // SAFETY: SSE2 is always available on x86_64; the unaligned load
        // reads exactly the 16 bytes of `full`.
        return unsafe {
            let d = _mm_loadu_si128(full.as_ptr().cast());
            let n = _mm_set1_epi8(now as i8);
            // d <= now (unsigned) exactly when max(d, now) == now
            _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(d, n), n)) as u32
        };
    }
    scalar_due_mask(block, now)
}

/// Asks the processor to fetch the cache line at `p` into its caches (a
/// hint; nothing on other targets).
#[inline]
pub(crate) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint: it never faults, whatever the
    // address, and reads nothing into the program
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// [`due_mask`] byte by byte.
fn scalar_due_mask(block: &[u8], now: u8) -> u32 {
    block
        .iter()
        .enumerate()
        .fold(0, |m, (j, &d)| m | (u32::from(d <= now) << j))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn due_masks_match_the_byte_scan() {
        // every `now`, blocks of every length, with values spread over the
        // byte's range (0 and DUE_NEVER among them)
        for now in 0..=u8::MAX {
            for p in 0..68u32 {
                let len = p as usize % (DUE_BLOCK + 1);
                let block: Vec<u8> = (0..len as u32)
                    .map(|j| match (j + p) % 7 {
                        0 => 0,
                        1 => DUE_NEVER,
                        _ => ((j * 97 + p * 31) % 256) as u8,
                    })
                    .collect();
                let mask = due_mask(&block, now);
                let bits: Vec<usize> = (0..32).filter(|&j| mask >> j & 1 == 1).collect();
                let scan: Vec<usize> = (0..len).filter(|&j| block[j] <= now).collect();
                assert_eq!(bits, scan, "{block:?} {now}");
            }
        }
    }
}
