//! A check of an HDF5 file's global heap collections before the HDF5 library reads it.
//!
//! Variable-length strings (every text attribute of our archives) live in global heap
//! collections. HDF5 2.2.0 decodes a collection object by object and moves on by the object's
//! stored size; an object of index 0 (free space) whose size is 0 leaves it where it was, and so
//! does an object whose size rounds, in HDF5's wrapping size_t arithmetic, to a step of 0: the
//! decoder loops for ever (`H5HG__cache_heap_deserialize` in `H5HGcache.c`). h5py and h5dump hang
//! on such a file as well. Fuzzing the archive readers found it in damaged `run.h5` and
//! `checkpoint.h5` files; this check walks every collection the same way HDF5 will and refuses
//! the file when a walk would not end, so a damaged file gets an error instead of a hang.

use super::ArchiveError;
use std::collections::HashSet;
use std::fs::File;
use std::io::Read;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::SystemTime;

/// A collection starts with this signature, then version 1, three reserved bytes and its size.
const MAGIC: &[u8; 4] = b"GCOL";
/// Signature, version, reserved, size (8-byte lengths, as every file we write).
const HEADER: u64 = 16;
/// Object header: index (2), reference count (2), reserved (4), size (8).
const OBJECT_HEADER: u64 = 16;
/// HDF5 refuses smaller collections before decoding their objects.
const MIN_SIZE: u64 = 4096;
/// Bytes scanned at a time for signatures.
const BLOCK: usize = 1 << 22;

/// Files (path, length, modification time) already checked by this process, so that a command
/// opening one file several times scans it once.
static CHECKED: Mutex<Option<HashSet<(PathBuf, u64, SystemTime)>>> = Mutex::new(None);

/// Refuse `path` if one of its global heap collections would make HDF5 loop for ever.
pub fn check(path: &Path) -> Result<(), ArchiveError> {
    let io = ArchiveError::io(path);
    let mut file = File::open(path).map_err(&io)?;
    let meta = file.metadata().map_err(&io)?;
    let key = (
        path.to_path_buf(),
        meta.len(),
        meta.modified().map_err(&io)?,
    );
    if CHECKED
        .lock()
        .is_ok_and(|s| s.as_ref().is_some_and(|s| s.contains(&key)))
    {
        return Ok(());
    }
    let len = meta.len();
    let mut buf = vec![0u8; BLOCK + MAGIC.len() - 1];
    // `buf[..keep]` holds the last bytes of the previous block, so a signature across two
    // blocks is found; `start` is the file offset of `buf[0]`.
    let (mut keep, mut start) = (0usize, 0u64);
    loop {
        let n = read_full(&mut file, &mut buf[keep..]).map_err(&io)?;
        if n == 0 {
            break;
        }
        let filled = keep + n;
        for at in memchr::memmem::find_iter(&buf[..filled], MAGIC) {
            let offset = start + at as u64;
            if let Some((object, size)) = looping_object(&file, offset, len).map_err(&io)? {
                return Err(ArchiveError::Format {
                    path: path.into(),
                    message: format!(
                        "damaged: the global heap collection at byte {offset} holds an object at byte \
                         {object} whose stored size ({size} bytes) the HDF5 library would never move \
                         past: it would loop for ever; the file cannot be read"
                    ),
                });
            }
        }
        keep = (MAGIC.len() - 1).min(filled);
        buf.copy_within(filled - keep..filled, 0);
        start += (filled - keep) as u64;
    }
    if let Ok(mut s) = CHECKED.lock() {
        s.get_or_insert_with(HashSet::new).insert(key);
    }
    Ok(())
}

/// Forget the files checked so far. A file rewritten in place with the same length inside one
/// tick of the file system's clock keeps its key; a harness that does so (the fuzzer) calls this.
pub fn forget() {
    if let Ok(mut s) = CHECKED.lock() {
        *s = None;
    }
}

/// Fill `buf` as far as the file goes; the number of bytes read.
fn read_full(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

/// Walk the collection whose signature is at `offset` as HDF5 decodes it: the offset and stored
/// size of an object on which the walk would stand still, or `None` when the walk ends (or HDF5 would refuse the
/// collection before walking it, or stop with an error on the way).
fn looping_object(file: &File, offset: u64, len: u64) -> std::io::Result<Option<(u64, u64)>> {
    let mut head = [0u8; HEADER as usize];
    if offset + HEADER > len {
        return Ok(None);
    }
    file.read_exact_at(&mut head, offset)?;
    let size = u64::from_le_bytes(head[8..16].try_into().expect("8 bytes"));
    if head[4] != 1 || size < MIN_SIZE || size > len - offset {
        return Ok(None);
    }
    let mut heap = vec![0u8; size as usize];
    file.read_exact_at(&mut heap, offset)?;
    let mut p = HEADER;
    while p < size {
        if p + OBJECT_HEADER > size {
            // The tail too short for a header is free space; the walk ends.
            return Ok(None);
        }
        let at = p as usize;
        let index = u16::from_le_bytes([heap[at], heap[at + 1]]);
        let object = u64::from_le_bytes(heap[at + 8..at + 16].try_into().expect("8 bytes"));
        // As HDF5 computes it, in size_t arithmetic that wraps: the header plus the object
        // rounded up to 8 bytes; a free-space object counts its header itself.
        let need = if index > 0 {
            OBJECT_HEADER.wrapping_add(object.wrapping_add(7) / 8 * 8)
        } else {
            object
        };
        if need == 0 {
            return Ok(Some((offset + p, object)));
        }
        if need > size - p {
            // HDF5 stops here with "ran off end of input buffer".
            return Ok(None);
        }
        p += need;
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file with a text attribute, as every archive has, and the offset of its collection.
    fn file_with_text(dir: &Path) -> (PathBuf, u64) {
        let path = dir.join("a.h5");
        let f = hdf5::File::create(&path).unwrap();
        crate::archive::h5::str_attr(&f, "pipeline_yaml", "name: a\nseed: 1\n").unwrap();
        drop(f);
        let bytes = std::fs::read(&path).unwrap();
        let at = memchr::memmem::find(&bytes, MAGIC).expect("a global heap collection") as u64;
        (path, at)
    }

    #[test]
    fn an_intact_file_passes_and_an_empty_free_space_object_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let (path, at) = file_with_text(dir.path());
        check(&path).unwrap();
        // Make the first object an empty free-space object: index 0, size 0.
        let mut bytes = std::fs::read(&path).unwrap();
        let first = (at + HEADER) as usize;
        bytes[first..first + 2].fill(0);
        bytes[first + 8..first + 16].fill(0);
        let damaged = dir.path().join("damaged.h5");
        std::fs::write(&damaged, &bytes).unwrap();
        let message = check(&damaged).unwrap_err().to_string();
        assert!(
            message.contains("damaged.h5") && message.contains("loop"),
            "{message}"
        );
        assert!(message.contains(&format!("byte {}", first)), "{message}");
    }

    /// An object size whose rounded length wraps to zero in HDF5's arithmetic stalls its walk
    /// too; a size that wraps to a small step does not, and neither overflows here (found by
    /// fuzzing: an overflow panic in this check).
    #[test]
    fn object_sizes_that_wrap_are_walked_as_hdf5_walks_them() {
        let dir = tempfile::tempdir().unwrap();
        let (path, at) = file_with_text(dir.path());
        let first = (at + HEADER) as usize;
        for (size, loops) in [
            (u64::MAX - 15, true),
            (u64::MAX, false),
            (u64::MAX - 7, false),
        ] {
            let mut bytes = std::fs::read(&path).unwrap();
            bytes[first..first + 2].copy_from_slice(&1u16.to_le_bytes());
            bytes[first + 8..first + 16].copy_from_slice(&size.to_le_bytes());
            let p = dir.path().join(format!("wrap{size}.h5"));
            std::fs::write(&p, &bytes).unwrap();
            assert_eq!(check(&p).is_err(), loops, "object size {size}");
        }
    }

    #[test]
    fn a_signature_across_two_scan_blocks_is_found() {
        let dir = tempfile::tempdir().unwrap();
        let (path, at) = file_with_text(dir.path());
        let bytes = std::fs::read(&path).unwrap();
        let at = at as usize;
        let size = u64::from_le_bytes(bytes[at + 8..at + 16].try_into().unwrap()) as usize;
        let mut collection = bytes[at..at + size].to_vec();
        collection[HEADER as usize..HEADER as usize + 2].fill(0);
        collection[HEADER as usize + 8..HEADER as usize + 16].fill(0);
        // Padding that puts the signature's middle on the first block's last byte.
        let mut padded = vec![0u8; BLOCK - 2];
        padded.extend_from_slice(&collection);
        let p = dir.path().join("padded.bin");
        std::fs::write(&p, &padded).unwrap();
        assert!(check(&p).is_err());
        // The same collection intact passes.
        padded[BLOCK - 2..].copy_from_slice(&bytes[at..at + size]);
        std::fs::write(&p, &padded).unwrap();
        check(&p).unwrap();
    }
}
