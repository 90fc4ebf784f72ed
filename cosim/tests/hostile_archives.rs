//! The hostile-archive corpus, built here at test time: link chains, zip bombs (honest and lying
//! headers), too many entries, colliding names, absolute and `..` names, device files, and a
//! 100 000-variable model description. Each is refused with its message, or handled.

mod common;
use common::*;
use cosim::fmu::archive::{self, Limits};
use std::path::{Path, PathBuf};
use std::time::Instant;
use zip::CompressionMethod::{Deflated, Stored};

const XML: &[u8] = b"<fmiModelDescription/>";

/// CPU time of this thread (s): the machine is shared, wall time says little.
fn cpu_time() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// The refusal of `read_description` (the path of `harness inspect`) as text.
fn refusal(fmu: &Path) -> String {
    match cosim::fmu::read_description(fmu) {
        Ok(_) => panic!("{} was accepted", fmu.display()),
        Err(e) => e.to_string(),
    }
}

/// A fresh directory `<scratch>/<name>/a/b/root` to unpack into: what escapes lands in b or a.
fn nested_root(name: &str) -> PathBuf {
    let top = scratch().join(name);
    let _ = std::fs::remove_dir_all(&top);
    let root = top.join("a/b/root");
    std::fs::create_dir_all(&root).unwrap();
    root
}

/// Bytes of all regular files under `dir`.
fn bytes_under(dir: &Path) -> u64 {
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        let t = e.file_type().unwrap();
        if t.is_dir() {
            n += bytes_under(&e.path());
        } else if t.is_file() {
            n += e.metadata().unwrap().len();
        }
    }
    n
}

/// Offsets of every local ("PK\3\4") and central ("PK\1\2") header of the entry `name`.
fn headers(bytes: &[u8], name: &[u8]) -> (Vec<usize>, Vec<usize>) {
    let (mut local, mut central) = (Vec::new(), Vec::new());
    for at in 0..bytes.len().saturating_sub(46) {
        let field = |o: usize| u16::from_le_bytes([bytes[at + o], bytes[at + o + 1]]) as usize;
        match &bytes[at..at + 4] {
            b"PK\x03\x04" if bytes[at + 30..].starts_with(name) && field(26) == name.len() => local.push(at),
            b"PK\x01\x02" if bytes[at + 46..].starts_with(name) && field(28) == name.len() => central.push(at),
            _ => {}
        }
    }
    (local, central)
}

/// Rewrites the archive at `path`, setting the declared uncompressed size of the entry `name`.
fn declare_size(path: &Path, name: &str, size: u32) {
    let mut b = std::fs::read(path).unwrap();
    let (local, central) = headers(&b, name.as_bytes());
    assert_eq!((local.len(), central.len()), (1, 1), "one entry '{name}'");
    b[local[0] + 22..local[0] + 26].copy_from_slice(&size.to_le_bytes());
    b[central[0] + 24..central[0] + 28].copy_from_slice(&size.to_le_bytes());
    std::fs::write(path, b).unwrap();
}

#[test]
fn a_chain_of_links_is_refused_at_its_first_link_and_nothing_escapes() {
    // Each link alone stays inside lexically; together m is two levels above the root.
    let entries = [
        Entry::File("modelDescription.xml", XML),
        Entry::Link("l2", "."),
        Entry::Link("l1", "l2/.."),
        Entry::Link("m", "l1/.."),
        Entry::File("m/x", b"escaped"),
    ];
    let fmu = zip_entries("chain.fmu", &entries, Stored);
    let e = refusal(&fmu);
    assert!(e.contains("chain.fmu") && e.contains("refusing entry 'l2'") && e.contains("symbolic link"), "{e}");
    let root = nested_root("chain");
    let e = archive::unpack_into(&fmu, &root, &Limits::default()).unwrap_err().to_string();
    assert!(e.contains("'l2'"), "{e}");
    let a = root.parent().unwrap().parent().unwrap();
    assert!(!a.join("x").exists() && !a.join("b/x").exists(), "a file escaped the unpack directory");
    assert_eq!(std::fs::read_dir(&root).unwrap().count(), 0, "nothing is written before every entry is checked");
}

#[test]
fn any_link_is_refused_even_one_that_stays_inside() {
    let fmu = zip_entries("innerlink2.fmu", &[Entry::File("resources/a.txt", b"a"), Entry::Link("resources/b.txt", "a.txt")], Stored);
    let e = refusal(&fmu);
    assert!(e.contains("refusing entry 'resources/b.txt'") && e.contains("symbolic link"), "{e}");
}

#[test]
fn nothing_is_written_through_a_link_already_in_the_directory() {
    // Defence in depth: if a link were in the directory (the archive cannot put one there), files
    // are not created through it.
    let root = nested_root("prelinked");
    let outside = root.parent().unwrap().join("outside");
    std::fs::create_dir(&outside).unwrap();
    std::os::unix::fs::symlink(&outside, root.join("resources")).unwrap();
    let fmu = zip_entries("prelinked.fmu", &[Entry::File("resources/data.txt", b"d")], Stored);
    let e = archive::unpack_into(&fmu, &root, &Limits::default()).unwrap_err().to_string();
    assert!(e.contains("'resources' exists and is not a directory"), "{e}");
    assert_eq!(std::fs::read_dir(&outside).unwrap().count(), 0);
    // Nor through a link at the file's own name.
    std::fs::remove_file(root.join("resources")).unwrap();
    std::os::unix::fs::symlink(outside.join("target.txt"), root.join("data.txt")).unwrap();
    let fmu = zip_entries("prelinked2.fmu", &[Entry::File("data.txt", b"d")], Stored);
    let e = archive::unpack_into(&fmu, &root, &Limits::default()).unwrap_err().to_string();
    assert!(e.contains("entry 'data.txt'") && e.contains("exists"), "{e}");
    assert!(!outside.join("target.txt").exists());
}

#[test]
fn names_that_leave_the_directory_are_refused() {
    for (file, name, why) in [
        ("abs.fmu", "/tmp/evil.txt", "absolute path"),
        ("drive.fmu", "C:/evil.dll", "drive letter"),
        ("dotdot.fmu", "resources/../../evil.txt", "'..'"),
        ("backslash.fmu", "resources\\..\\..\\evil.txt", "'..'"),
    ] {
        let fmu = zip_entries(file, &[Entry::File("modelDescription.xml", XML), Entry::File(name, b"x")], Stored);
        let e = refusal(&fmu);
        assert!(e.contains(&format!("refusing entry '{name}'")) && e.contains(why), "{name}: {e}");
    }
}

#[test]
fn colliding_names_are_refused() {
    let cases: [(&str, &[Entry], &str); 5] = [
        ("case.fmu", &[Entry::File("modelDescription.xml", XML), Entry::File("ModelDescription.xml", XML)], "same path as the entry 'modelDescription.xml'"),
        ("slash.fmu", &[Entry::File("resources/a.txt", b"1"), Entry::File("resources\\a.txt", b"2")], "same path as the entry 'resources/a.txt'"),
        ("dot.fmu", &[Entry::File("resources/a.txt", b"1"), Entry::File("./resources/a.txt", b"2")], "same path"),
        ("fileparent.fmu", &[Entry::File("resources", b"1"), Entry::File("resources/a.txt", b"2")], "inside 'resources', which is a file"),
        ("dirfile.fmu", &[Entry::File("Resources/a.txt", b"1"), Entry::File("resources", b"2")], "the entry 'Resources/a.txt' is inside"),
    ];
    for (file, entries, why) in cases {
        let e = refusal(&zip_entries(file, entries, Stored));
        assert!(e.contains(file) && e.contains("refusing entry") && e.contains(why), "{file}: {e}");
    }
    // A directory named twice is harmless.
    let ok = zip_entries("dirtwice.fmu", &[Entry::Dir("resources/"), Entry::Dir("Resources/"), Entry::File("resources/a.txt", b"1")], Stored);
    assert!(!refusal(&ok).contains("refusing"), "{}", refusal(&ok));
}

#[test]
fn an_exactly_duplicated_name_is_refused() {
    // The zip writer refuses duplicates, so rename the second entry in place; the zip reader would
    // keep only one of the two.
    let fmu = zip_entries("dup.fmu", &[Entry::File("modelDescription.xml", XML), Entry::File("modelDescriptioX.xml", b"<other/>")], Stored);
    let mut b = std::fs::read(&fmu).unwrap();
    let (local, central) = headers(&b, b"modelDescriptioX.xml");
    for at in local.iter().map(|h| h + 30).chain(central.iter().map(|h| h + 46)) {
        b[at + 15] = b'n';
    }
    std::fs::write(&fmu, b).unwrap();
    let e = refusal(&fmu);
    assert!(e.contains("refusing entry 'modelDescription.xml'") && e.contains("more than one entry of this name"), "{e}");
}

#[test]
fn device_files_fifos_and_sockets_are_refused() {
    for (file, kind, t) in [("chr.fmu", "character device", 0o020000u32), ("blk.fmu", "block device", 0o060000), ("fifo.fmu", "FIFO", 0o010000), ("sock.fmu", "socket", 0o140000)] {
        let fmu = zip_entries(file, &[Entry::File("modelDescription.xml", XML), Entry::File("resources/dev", b"")], Stored);
        let mut b = std::fs::read(&fmu).unwrap();
        let (_, central) = headers(&b, b"resources/dev");
        let c = central[0];
        b[c + 5] = 3; // made by Unix: the high 16 bits of the external attributes are st_mode
        b[c + 38..c + 42].copy_from_slice(&((t | 0o644) << 16).to_le_bytes());
        std::fs::write(&fmu, b).unwrap();
        let e = refusal(&fmu);
        assert!(e.contains("refusing entry 'resources/dev'") && e.contains(kind), "{file}: {e}");
    }
}

#[test]
fn a_zip_bomb_is_refused_before_it_is_written() {
    // 64 MiB of zeros deflate to about 64 KiB: 1000:1, the ratio of a bomb, not of an FMU.
    let zeros = vec![0u8; 64 << 20];
    let fmu = zip_entries("bomb.fmu", &[Entry::File("modelDescription.xml", XML), Entry::File("resources/zeros.bin", &zeros)], Deflated);
    assert!(std::fs::metadata(&fmu).unwrap().len() < 200_000);
    let e = refusal(&fmu);
    assert!(e.contains("entry 'resources/zeros.bin' declares") && e.contains("ratio above the 1000:1") && e.contains("HARNESS_ARCHIVE_LIMITS"), "{e}");
    let root = nested_root("bomb");
    assert!(archive::unpack_into(&fmu, &root, &Limits::default()).is_err());
    assert_eq!(bytes_under(&root), 0, "refused from the headers, before writing");
    // A larger ratio limit lets it through.
    let root = nested_root("bomb-allowed");
    archive::unpack_into(&fmu, &root, &Limits { ratio: 100_000, ..Limits::default() }).unwrap();
    assert_eq!(bytes_under(&root), (64 << 20) + XML.len() as u64);
}

#[test]
fn sizes_declared_beyond_the_total_are_refused_before_writing() {
    // Three entries that each declare 1 GiB (each under a per-entry limit, 3 GiB together), from
    // 1.1 MB stored each (a ratio under 1000:1).
    let names = ["resources/a", "resources/b", "resources/c"];
    let content: Vec<u8> = (0..1_100_000u32).map(|i| ((i * 7919) >> 3) as u8).collect();
    let entries: Vec<Entry> = names.iter().map(|n| Entry::File(n, &content)).collect();
    let fmu = zip_entries("declared.fmu", &entries, Stored);
    for n in names {
        declare_size(&fmu, n, 1 << 30);
    }
    let e = refusal(&fmu);
    assert!(e.contains("the entries declare 3221225472 bytes (3.000 GiB) unpacked, more than the 2147483648 bytes (2.000 GiB) allowed"), "{e}");
}

#[test]
fn a_bomb_with_lying_headers_stops_at_the_limit_while_streaming() {
    // Each entry claims 1000 bytes but inflates to 8 MiB; the bytes written are counted, and
    // writing stops before the total limit is passed.
    let zeros = vec![0u8; 8 << 20];
    let names = ["resources/a", "resources/b", "resources/c", "resources/d"];
    let entries: Vec<Entry> = names.iter().map(|n| Entry::File(n, &zeros)).collect();
    let fmu = zip_entries("liar.fmu", &entries, Deflated);
    for n in names {
        declare_size(&fmu, n, 1000);
    }
    let limits = Limits { total_bytes: 20 << 20, ratio: 100_000, ..Limits::default() };
    let root = nested_root("liar");
    let e = archive::unpack_into(&fmu, &root, &limits).unwrap_err().to_string();
    assert!(e.contains("entry 'resources/c' inflates past the 20971520 bytes (20.000 MiB) allowed for the whole archive"), "{e}");
    let written = bytes_under(&root);
    assert!((16 << 20..=20 << 20).contains(&written), "{written} bytes written");
    // The ratio is checked while streaming too: 8 MiB from about 8 KiB.
    let root = nested_root("liar-ratio");
    let e = archive::unpack_into(&fmu, &root, &Limits { ratio: 100, ..Limits::default() }).unwrap_err().to_string();
    assert!(e.contains("entry 'resources/a' inflates to more than") && e.contains("ratio above the 100:1"), "{e}");
    assert!(bytes_under(&root) <= 2 << 20);
}

#[test]
fn too_many_entries_are_refused() {
    let names: Vec<String> = (0..100_001).map(|i| format!("resources/{i}")).collect();
    let entries: Vec<Entry> = names.iter().map(|n| Entry::File(n, b"")).collect();
    let fmu = zip_entries("many-entries.fmu", &entries, Stored);
    let e = refusal(&fmu);
    assert!(e.contains("more than 100000 entries") && e.contains("HARNESS_ARCHIVE_LIMITS"), "{e}");
    // Within a raised limit it unpacks (and fails later for its missing model description).
    let root = nested_root("many-entries");
    archive::unpack_into(&fmu, &root, &Limits { entries: 200_000, ..Limits::default() }).unwrap();
    assert_eq!(std::fs::read_dir(root.join("resources")).unwrap().count(), 100_001);
}

#[test]
fn a_model_description_of_100k_variables_parses_in_linear_time() {
    let n = 100_000;
    let xml = many_variables_xml(n, None);
    let (t, cpu) = (Instant::now(), cpu_time());
    let md = cosim::fmu::ModelDescription::parse(&xml, "many.xml").unwrap();
    let (parse, parse_cpu) = (t.elapsed().as_secs_f64(), cpu_time() - cpu);
    assert_eq!(md.variables.len(), n);
    let last = md.variables.last().unwrap();
    assert_eq!((last.name.as_str(), last.value_reference, last.start.as_deref(), last.unit.as_deref()), ("block0.p100000", 100_000, Some("100000.5"), Some("m")));
    // Line numbers in messages stay exact: the last variable is on line 4 + n.
    let bad = "    <ScalarVariable name=\"bad\" valueReference=\"7\" causality=\"sideways\"><Real/></ScalarVariable>";
    let e = cosim::fmu::ModelDescription::parse(&many_variables_xml(n, Some(bad)), "many.xml").unwrap_err().to_string();
    assert!(e.contains(&format!("line {}: variable 'bad': causality=\"sideways\"", 4 + n)), "{e}");
    let broken = "    <ScalarVariable name=\"broken\" valueReference=\"7\"><Real></ScalarVariable>";
    let e = cosim::fmu::ModelDescription::parse(&many_variables_xml(n, Some(broken)), "many.xml").unwrap_err().to_string();
    assert!(e.contains(&format!("malformed XML near line {}", 4 + n)), "{e}");
    // A regression guard far above the measured time (under 0.5 s CPU in release); the quadratic
    // line lookup took minutes at this size (16 s at 20k, 82 s at 40k).
    println!("parsed {n} variables ({} MB) in {parse:.3} s, {parse_cpu:.3} s CPU", xml.len() / 1_000_000);
    assert!(parse < 20.0, "{parse} s to parse {n} variables");
}

#[test]
fn inspect_of_a_100k_variable_fmu() {
    let lib = c_library("Oscillator.c", &[], "Oscillator.so");
    let fmu = c_fmu("Many", &many_variables_xml(100_000, None), &lib, "Many");
    let (t, cpu) = (Instant::now(), cpu_time());
    let loaded = cosim::fmu::Fmu::load(&fmu).unwrap();
    let report = cosim::inspect::report(&loaded);
    let (took, took_cpu) = (t.elapsed().as_secs_f64(), cpu_time() - cpu);
    println!("Fmu::load + inspect::report of 100000 variables: {took:.3} s, {took_cpu:.3} s CPU");
    assert!(report.contains("parameters (100000):") && report.contains("block0.p100000"), "{}", &report[..500.min(report.len())]);
    assert!(took < 20.0, "{took} s");
}
