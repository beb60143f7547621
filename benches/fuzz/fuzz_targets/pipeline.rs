//! Pipeline text -> validated pipeline: any input is accepted or refused, never a panic, and
//! every refusal names the file.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Err(errors) = dempipe::config::parse(&text, Path::new("fuzzed.yaml")) {
        assert!(!errors.is_empty(), "a refusal with no error");
        for e in errors {
            let m = e.to_string();
            assert!(m.contains("fuzzed.yaml"), "error without the file name: {m}");
        }
    }
});
