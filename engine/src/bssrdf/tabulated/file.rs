//! The table's file: little-endian, a versioned header, the axes, the values and a checksum,
//! every part checked on reading with an error that says which part is wrong.
//!
//! ```text
//! "LUCENTSD"  magic (8 bytes)
//! u32         format version (FORMAT_VERSION)
//! u32 x 6     node counts: eta, g, s, cos_i; bins: radial, azimuth
//! u32         the first albedo node with slices at g > 0 (Table::g_first_s)
//! f32 x 3     inner, outer_mfp, outer_ranges
//! u64         photons per slice
//! f32 ...     eta nodes, g nodes, s nodes, cos_i nodes, then the values at g = 0
//!             [eta][s][cos_i][radial][azimuth], then those at g > 0
//!             [eta][g - 1][s - g_first_s][cos_i][radial][azimuth]
//! u64         FNV-1a hash of every byte before it
//! ```

use super::Table;

const MAGIC: &[u8; 8] = b"LUCENTSD";
/// The version this build reads and writes.
pub const FORMAT_VERSION: u32 = 2;
/// Largest node or bin count accepted on any axis (a damaged count must not allocate gigabytes).
const MAX_COUNT: u32 = 4096;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The file's bytes for `table`.
pub fn encode(table: &Table) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend(FORMAT_VERSION.to_le_bytes());
    for n in [
        table.etas.len(),
        table.g.len(),
        table.s.len(),
        table.cos_i.len(),
        table.radial,
        table.azimuth,
        table.g_first_s,
    ] {
        out.extend((n as u32).to_le_bytes());
    }
    for v in [table.inner, table.outer_mfp, table.outer_ranges] {
        out.extend(v.to_le_bytes());
    }
    out.extend(table.photons.to_le_bytes());
    for v in table
        .etas
        .iter()
        .chain(&table.g)
        .chain(&table.s)
        .chain(&table.cos_i)
        .chain(&table.values)
        .chain(&table.anisotropic)
    {
        out.extend(v.to_le_bytes());
    }
    let hash = fnv1a(&out);
    out.extend(hash.to_le_bytes());
    out
}

/// Reads the bytes in order, failing with the name of what is missing.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| {
            format!(
                "the file ends at byte {} inside {what} (truncated)",
                self.bytes.len()
            )
        })?;
        let part = &self.bytes[self.at..end];
        self.at = end;
        Ok(part)
    }

    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }

    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().expect("8 bytes"),
        ))
    }

    fn f32s(&mut self, n: usize, what: &str) -> Result<Vec<f32>, String> {
        let bytes = self.take(n * 4, what)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")))
            .collect())
    }
}

fn increasing(nodes: &[f32], what: &str, lo: f32, hi: f32) -> Result<(), String> {
    let inside = nodes.iter().all(|v| v.is_finite() && (lo..=hi).contains(v));
    if !inside || nodes.windows(2).any(|w| w[0] >= w[1]) {
        return Err(format!(
            "the {what} nodes {nodes:?} are not increasing values in [{lo}, {hi}]"
        ));
    }
    Ok(())
}

/// The table in `bytes`, or what is wrong with them.
pub fn decode(bytes: &[u8]) -> Result<Table, String> {
    let mut r = Reader { bytes, at: 0 };
    if r.take(8, "the magic number")? != MAGIC {
        return Err("not a Lucent S_d table (the file does not start with LUCENTSD)".into());
    }
    let version = r.u32("the format version")?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "format version {version}; this build reads version {FORMAT_VERSION} (regenerate \
             the table with `lucent bssrdf --tabulate`)"
        ));
    }
    let mut counts = [0usize; 6];
    for (n, what) in counts
        .iter_mut()
        .zip(["eta", "g", "albedo", "cos_i", "radial", "azimuth"])
    {
        let v = r.u32("the node counts")?;
        if !(1..=MAX_COUNT).contains(&v) {
            return Err(format!("{what} count {v} (expected 1 to {MAX_COUNT})"));
        }
        *n = v as usize;
    }
    let [ne, ng, ns, nc, radial, azimuth] = counts;
    let g_first_s = r.u32("the first albedo node at g > 0")? as usize;
    if g_first_s > ns {
        return Err(format!(
            "the first albedo node at g > 0 is {g_first_s} (expected at most the {ns} albedo nodes)"
        ));
    }
    let geometry = r.f32s(3, "the radial grid")?;
    let (inner, outer_mfp, outer_ranges) = (geometry[0], geometry[1], geometry[2]);
    if !(inner > 0.0 && outer_mfp > inner && outer_ranges > 0.0 && outer_ranges.is_finite()) {
        return Err(format!(
            "radial grid inner = {inner}, outer_mfp = {outer_mfp}, outer_ranges = \
             {outer_ranges} (expected 0 < inner < outer_mfp, outer_ranges > 0)"
        ));
    }
    let photons = r.u64("the photon count")?;
    let etas = r.f32s(ne, "the eta nodes")?;
    let g = r.f32s(ng, "the g nodes")?;
    let s = r.f32s(ns, "the albedo nodes")?;
    let cos_i = r.f32s(nc, "the cos_i nodes")?;
    increasing(&etas, "eta", 1.0, 4.0)?;
    increasing(&g, "g", 0.0, 0.999)?;
    if g[0] != 0.0 {
        return Err(format!("the g nodes {g:?} do not start at 0"));
    }
    increasing(&s, "albedo (s = sqrt(1 - alpha'))", f32::MIN_POSITIVE, 1.0)?;
    increasing(&cos_i, "cos_i", 0.0, 1.0)?;
    let slice = radial * azimuth;
    let values = r.f32s(ne * ns * nc * slice, "the values")?;
    let anisotropic = r.f32s(
        ne * (ng - 1) * (ns - g_first_s) * nc * slice,
        "the values at g > 0",
    )?;
    if let Some(k) = values
        .iter()
        .chain(&anisotropic)
        .position(|v| !(v.is_finite() && *v >= 0.0))
    {
        return Err(format!(
            "value {k} is {} (expected finite, >= 0)",
            values.iter().chain(&anisotropic).nth(k).expect("found")
        ));
    }
    let hashed = r.at;
    let hash = r.u64("the checksum")?;
    if hash != fnv1a(&bytes[..hashed]) {
        return Err("the checksum does not match the contents (damaged file)".into());
    }
    if r.at != bytes.len() {
        return Err(format!(
            "{} bytes after the checksum (expected the file to end there)",
            bytes.len() - r.at
        ));
    }
    Ok(Table {
        etas,
        g,
        g_first_s,
        s,
        cos_i,
        radial,
        azimuth,
        inner,
        outer_mfp,
        outer_ranges,
        photons,
        values,
        anisotropic,
    })
}
