#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| texfilter_fuzz::texture_decode(data));
