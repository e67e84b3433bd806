//! The signature index: a database's signatures in the classifier's form, dense and compact,
//! with a binary encoding so that a diagnosis reads a few megabytes instead of decoding
//! millions of Parquet rows.
//!
//! One entry per converged faulted case: its fault, blades, severity, speed and dissimilarity
//! draw, and the change from its baseline of every seat-velocity harmonic (cos, sin in in/s, in
//! the order of [`SignatureIndex::vib_keys`]) and of every blade's track (flap, lag in in). The
//! values are physical, not scaled, so any thresholds file can be applied at diagnosis time.
//!
//! Encoding (little-endian): the magic `RFSIGIX`, a format byte, the dataset fingerprint (u64),
//! the code version (string), then the body, then a word-wise FNV-1a 64 checksum of everything
//! before it;
//! a string is a u32 length and UTF-8 bytes, an optional number a flag byte and the value.

use std::collections::BTreeMap;

use super::limits::{MAX_BLADES, MAX_CHANGE, MAX_HARMONIC, MAX_SPEED_KT, MAX_WEIGHT_LB};
use super::signatures::Signature;
use crate::fault::KindSet;
use crate::hash::Fnv64;

const MAGIC: &[u8; 7] = b"RFSIGIX";
const FORMAT: u8 = 2;

/// One faulted case's signature, dense.
#[derive(Clone, Debug, PartialEq)]
pub struct IndexEntry {
    pub fault_name: String,
    pub fault_kind: KindSet,
    pub blades: Vec<u32>,
    pub severity: f64,
    pub unit: String,
    pub speed_kt: f64,
    /// Gross weight, lb; None for a wind-tunnel trim (one weight for the classifier).
    pub weight_lb: Option<f64>,
    pub draw: Option<u32>,
    /// Per [`SignatureIndex::vib_keys`] entry: (cos, sin) change, in/s; NaN where the case has
    /// no such reading.
    pub vib: Vec<[f64; 2]>,
    /// Per blade 1..=nb: (flap, lag) track change, in; NaN where the case has none.
    pub track: Vec<[f64; 2]>,
}

/// A signature database in the classifier's form.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SignatureIndex {
    /// Blade count.
    pub nb: u32,
    /// The seat-velocity readings: (station, harmonic), sorted.
    pub vib_keys: Vec<(String, u32)>,
    pub entries: Vec<IndexEntry>,
}

/// Why bytes are not an index.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum IndexError {
    #[error("not a rotorfault signature index")]
    NotAnIndex,
    #[error("signature index format {0}, this build reads {FORMAT}")]
    Format(u8),
    #[error("signature index is truncated or corrupt")]
    Corrupt,
    /// Well-formed, but a field is not one a dataset can give (see [`SignatureIndex::validate`]).
    #[error("signature index: {0}")]
    Invalid(String),
}

impl SignatureIndex {
    /// The index of `sigs`: the faulted cases with a severity and a speed, and their seat
    /// velocity (in/s) and track changes.
    pub fn from_signatures(sigs: &[Signature]) -> SignatureIndex {
        let mut keys = BTreeMap::new();
        let mut nb = 0u32;
        for s in sigs {
            for d in &s.deltas {
                match (d.key.source.as_str(), d.key.unit.as_str()) {
                    ("station", "in/s") => {
                        keys.insert((d.key.component.clone(), d.key.harmonic), ());
                    }
                    ("track", _) => nb = nb.max(d.key.blade.unwrap_or(0)),
                    _ => {}
                }
            }
        }
        let vib_keys: Vec<(String, u32)> = keys.into_keys().collect();
        let slot: BTreeMap<&(String, u32), usize> =
            vib_keys.iter().enumerate().map(|(i, k)| (k, i)).collect();
        let entries = sigs
            .iter()
            .filter_map(|s| {
                let (severity, speed_kt) = (s.case.severity?, s.case.speed_kt?);
                let mut vib = vec![[f64::NAN; 2]; vib_keys.len()];
                let mut track = vec![[f64::NAN; 2]; nb as usize];
                let mut any = false;
                for d in &s.deltas {
                    match (d.key.source.as_str(), d.key.unit.as_str()) {
                        ("station", "in/s") => {
                            let k = (d.key.component.clone(), d.key.harmonic);
                            if let Some(&i) = slot.get(&k) {
                                vib[i] = [d.change.cos, d.change.sin];
                                any = true;
                            }
                        }
                        ("track", _) => {
                            let Some(b) = d.key.blade.filter(|b| (1..=nb).contains(b)) else {
                                continue;
                            };
                            let c = if d.key.component == "flap" { 0 } else { 1 };
                            track[b as usize - 1][c] = d.change.cos;
                            any = true;
                        }
                        _ => {}
                    }
                }
                any.then(|| IndexEntry {
                    fault_name: s.case.fault_name.clone(),
                    fault_kind: s.case.fault_kind.clone(),
                    blades: s
                        .case
                        .fault_blades
                        .split(',')
                        .filter_map(|b| b.trim().parse().ok())
                        .collect(),
                    severity,
                    unit: s.case.severity_unit.clone().unwrap_or_default(),
                    speed_kt,
                    weight_lb: s.case.weight_lb,
                    draw: s.case.draw,
                    vib,
                    track,
                })
            })
            .collect();
        SignatureIndex {
            nb,
            vib_keys,
            entries,
        }
    }

    /// The encoded index, stamped with the dataset `fingerprint` and the code `version`.
    pub fn to_bytes(&self, fingerprint: u64, version: &str) -> Vec<u8> {
        let mut w = Vec::with_capacity(64 + self.entries.len() * (64 + 16 * self.width()));
        w.extend_from_slice(MAGIC);
        w.push(FORMAT);
        w.extend_from_slice(&fingerprint.to_le_bytes());
        put_str(&mut w, version);
        put_u32(&mut w, self.nb);
        put_u32(&mut w, self.vib_keys.len() as u32);
        for (s, n) in &self.vib_keys {
            put_str(&mut w, s);
            put_u32(&mut w, *n);
        }
        put_u32(&mut w, self.entries.len() as u32);
        for e in &self.entries {
            put_str(&mut w, &e.fault_name);
            put_str(&mut w, &e.fault_kind.to_string());
            put_u32(&mut w, e.blades.len() as u32);
            for b in &e.blades {
                put_u32(&mut w, *b);
            }
            w.extend_from_slice(&e.severity.to_le_bytes());
            put_str(&mut w, &e.unit);
            w.extend_from_slice(&e.speed_kt.to_le_bytes());
            put_opt(&mut w, e.weight_lb);
            match e.draw {
                Some(d) => {
                    w.push(1);
                    put_u32(&mut w, d);
                }
                None => w.push(0),
            }
            for v in e.vib.iter().chain(&e.track) {
                w.extend_from_slice(&v[0].to_le_bytes());
                w.extend_from_slice(&v[1].to_le_bytes());
            }
        }
        let h = checksum(&w);
        w.extend_from_slice(&h.to_le_bytes());
        w
    }

    /// Decodes an index (checking its hash, then every field with [`Self::validate`]) with the
    /// stamp it carries.
    pub fn from_bytes(bytes: &[u8]) -> Result<(SignatureIndex, u64, String), IndexError> {
        let mut r = Reader::new(bytes)?;
        let fingerprint = r.u64()?;
        let version = r.string()?;
        let nb = r.u32()?;
        let nk = r.u32()? as usize;
        let mut vib_keys = Vec::with_capacity(nk.min(1 << 16));
        for _ in 0..nk {
            let s = r.string()?;
            vib_keys.push((s, r.u32()?));
        }
        let ne = r.u32()? as usize;
        let mut entries = Vec::with_capacity(ne.min(1 << 20));
        for _ in 0..ne {
            let fault_name = r.string()?;
            let fault_kind = r
                .string()?
                .parse::<KindSet>()
                .map_err(|e| IndexError::Invalid(format!("entry {}: {e}", entries.len())))?;
            let n = r.u32()? as usize;
            let blades = (0..n).map(|_| r.u32()).collect::<Result<_, _>>()?;
            let severity = r.f64()?;
            let unit = r.string()?;
            let speed_kt = r.f64()?;
            let weight_lb = match r.byte()? {
                0 => None,
                1 => Some(r.f64()?),
                _ => return Err(IndexError::Corrupt),
            };
            let draw = match r.byte()? {
                0 => None,
                1 => Some(r.u32()?),
                _ => return Err(IndexError::Corrupt),
            };
            let vib = r.pairs(nk)?;
            let track = r.pairs(nb as usize)?;
            entries.push(IndexEntry {
                fault_name,
                fault_kind,
                blades,
                severity,
                unit,
                speed_kt,
                weight_lb,
                draw,
                vib,
                track,
            });
        }
        if r.at != r.body.len() {
            return Err(IndexError::Corrupt);
        }
        let ix = SignatureIndex {
            nb,
            vib_keys,
            entries,
        };
        ix.validate().map_err(IndexError::Invalid)?;
        Ok((ix, fingerprint, version))
    }

    /// Checks every field against what a dataset can give: the blade count within
    /// 1..=[`MAX_BLADES`] (0: no track), each entry's blades within
    /// 1..=nb, its fault kinds (a [`KindSet`], parsed when decoded) not empty and its unit one
    /// of theirs, severity finite, speed within the records' range, every change NaN
    /// (not measured) or finite within +/-[`MAX_CHANGE`], the vibration keys sorted, distinct,
    /// named and of harmonics 1..=[`MAX_HARMONIC`].
    pub fn validate(&self) -> Result<(), String> {
        if self.nb > MAX_BLADES {
            return Err(format!("blade count {} above {MAX_BLADES}", self.nb));
        }
        for w in self.vib_keys.windows(2) {
            if w[0] >= w[1] {
                return Err(format!(
                    "vibration keys not sorted and distinct at {:?}, {:?}",
                    w[0], w[1]
                ));
            }
        }
        for (s, n) in &self.vib_keys {
            if s.is_empty() || !(1..=MAX_HARMONIC).contains(n) {
                return Err(format!(
                    "vibration key ({s:?}, {n}) is not a sensor harmonic"
                ));
            }
        }
        let max_blade = if self.nb == 0 { MAX_BLADES } else { self.nb };
        for (i, e) in self.entries.iter().enumerate() {
            let bad = |m: String| format!("entry {i} ({}): {m}", e.fault_name);
            if e.blades.is_empty() || e.blades.iter().any(|b| !(1..=max_blade).contains(b)) {
                return Err(bad(format!(
                    "blades {:?} outside 1..={max_blade}",
                    e.blades
                )));
            }
            if e.fault_kind.is_none() {
                return Err(bad("no fault kind".into()));
            }
            if !e
                .fault_kind
                .kinds()
                .iter()
                .any(|k| k.units().iter().any(|u| u.suffix() == e.unit))
            {
                return Err(bad(format!(
                    "unit {:?} is not one of {}'s",
                    e.unit, e.fault_kind
                )));
            }
            if !e.severity.is_finite() {
                return Err(bad(format!("severity {}", e.severity)));
            }
            if !(e.speed_kt.is_finite() && (0.0..=MAX_SPEED_KT).contains(&e.speed_kt)) {
                return Err(bad(format!("speed {} kt", e.speed_kt)));
            }
            if let Some(w) = e.weight_lb
                && !(w.is_finite() && (1.0..=MAX_WEIGHT_LB).contains(&w))
            {
                return Err(bad(format!("weight {w} lb")));
            }
            if e.vib.len() != self.vib_keys.len() || e.track.len() != self.nb as usize {
                return Err(bad("readings do not match the keys".into()));
            }
            if let Some(v) = e
                .vib
                .iter()
                .chain(&e.track)
                .flatten()
                .find(|v| !(v.is_nan() || v.abs() <= MAX_CHANGE))
            {
                return Err(bad(format!("change {v} outside +/-{MAX_CHANGE}")));
            }
        }
        Ok(())
    }

    /// Numbers per entry: (cos, sin) per vibration reading and (flap, lag) per blade.
    fn width(&self) -> usize {
        self.vib_keys.len() + self.nb as usize
    }
}

/// FNV-1a over 64-bit little-endian words (the tail zero-padded) and the length: eight times
/// fewer multiplications than byte-wise FNV, ample to detect a damaged or truncated file.
fn checksum(bytes: &[u8]) -> u64 {
    let mut h = Fnv64::new().finish();
    let mut chunks = bytes.chunks_exact(8);
    for c in &mut chunks {
        let mut a = [0u8; 8];
        a.copy_from_slice(c);
        h = (h ^ u64::from_le_bytes(a)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    let mut a = [0u8; 8];
    a[..chunks.remainder().len()].copy_from_slice(chunks.remainder());
    h = (h ^ u64::from_le_bytes(a)).wrapping_mul(0x0000_0100_0000_01b3);
    (h ^ bytes.len() as u64).wrapping_mul(0x0000_0100_0000_01b3)
}

/// An optional number: a flag byte, then the value when there is one.
fn put_opt(w: &mut Vec<u8>, v: Option<f64>) {
    match v {
        Some(v) => {
            w.push(1);
            w.extend_from_slice(&v.to_le_bytes());
        }
        None => w.push(0),
    }
}

fn put_u32(w: &mut Vec<u8>, v: u32) {
    w.extend_from_slice(&v.to_le_bytes());
}

fn put_str(w: &mut Vec<u8>, s: &str) {
    put_u32(w, s.len() as u32);
    w.extend_from_slice(s.as_bytes());
}

struct Reader<'a> {
    body: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// Checks the magic, format and trailing hash; positions after the format byte.
    fn new(bytes: &'a [u8]) -> Result<Reader<'a>, IndexError> {
        if bytes.len() < MAGIC.len() + 1 + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(IndexError::NotAnIndex);
        }
        let f = bytes[MAGIC.len()];
        if f != FORMAT {
            return Err(IndexError::Format(f));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let want = u64::from_le_bytes(tail.try_into().map_err(|_| IndexError::Corrupt)?);
        if checksum(body) != want {
            return Err(IndexError::Corrupt);
        }
        Ok(Reader {
            body,
            at: MAGIC.len() + 1,
        })
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], IndexError> {
        let end = self.at.checked_add(n).ok_or(IndexError::Corrupt)?;
        let s = self.body.get(self.at..end).ok_or(IndexError::Corrupt)?;
        self.at = end;
        Ok(s)
    }
    fn byte(&mut self) -> Result<u8, IndexError> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, IndexError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, IndexError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self) -> Result<f64, IndexError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// `n` pairs of numbers, read in one piece.
    fn pairs(&mut self, n: usize) -> Result<Vec<[f64; 2]>, IndexError> {
        let b = self.take(n.checked_mul(16).ok_or(IndexError::Corrupt)?)?;
        let f = |c: &[u8]| {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            f64::from_le_bytes(a)
        };
        Ok(b.chunks_exact(16)
            .map(|c| [f(&c[..8]), f(&c[8..])])
            .collect())
    }
    fn string(&mut self) -> Result<String, IndexError> {
        let n = self.u32()? as usize;
        let b = self.take(n)?;
        String::from_utf8(b.to_vec()).map_err(|_| IndexError::Corrupt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fault::FaultKind;

    fn sample() -> SignatureIndex {
        SignatureIndex {
            nb: 4,
            vib_keys: vec![("copilot_vertical".into(), 1), ("pilot_vertical".into(), 1)],
            entries: vec![
                IndexEntry {
                    fault_name: "pitch_link".into(),
                    fault_kind: FaultKind::PitchLink.into(),
                    blades: vec![1],
                    severity: -10.0,
                    unit: "clicks".into(),
                    speed_kt: 80.0,
                    weight_lb: Some(19_000.0),
                    draw: Some(2),
                    vib: vec![[0.1, -0.2], [f64::NAN, 0.3]],
                    track: vec![[1.0, 0.5], [-0.3, -0.1], [-0.3, -0.2], [-0.4, -0.2]],
                },
                IndexEntry {
                    fault_name: "mass".into(),
                    fault_kind: FaultKind::MassImbalance.into(),
                    blades: vec![1, 3],
                    severity: 4.0,
                    unit: "lb".into(),
                    speed_kt: 0.0,
                    weight_lb: None,
                    draw: None,
                    vib: vec![[0.0, 1.0], [2.0, 3.0]],
                    track: vec![[0.0; 2]; 4],
                },
            ],
        }
    }

    /// NaN != NaN, so compare the encodings of the decoded index.
    #[test]
    fn round_trip_is_exact() {
        let ix = sample();
        let b = ix.to_bytes(0xdead_beef, "0.1.0-abc");
        let (back, fp, v) = SignatureIndex::from_bytes(&b).unwrap();
        assert_eq!((fp, v.as_str()), (0xdead_beef, "0.1.0-abc"));
        assert_eq!(back.to_bytes(fp, &v), b);
        assert_eq!(back.entries[1], ix.entries[1]);
    }

    #[test]
    fn damage_is_detected_not_misread() {
        let b = sample().to_bytes(1, "v");
        assert_eq!(
            SignatureIndex::from_bytes(b"PAR1xxxxxxxxxxxxxxx").unwrap_err(),
            IndexError::NotAnIndex
        );
        for cut in [10, b.len() / 2, b.len() - 1] {
            assert!(SignatureIndex::from_bytes(&b[..cut]).is_err(), "cut {cut}");
        }
        let mut flipped = b.clone();
        flipped[40] ^= 1;
        assert_eq!(
            SignatureIndex::from_bytes(&flipped).unwrap_err(),
            IndexError::Corrupt
        );
        // A kind no build knows, under a valid checksum: refused, naming it.
        let body = &b[..b.len() - 8];
        let at = body
            .windows(10)
            .position(|w| w == b"pitch_link".as_slice())
            .unwrap();
        let at = at
            + 10
            + body[at + 10..]
                .windows(10)
                .position(|w| w == b"pitch_link".as_slice())
                .unwrap();
        let mut bogus = body.to_vec();
        bogus[at..at + 10].copy_from_slice(b"bogus_kind");
        let h = checksum(&bogus);
        bogus.extend_from_slice(&h.to_le_bytes());
        let e = SignatureIndex::from_bytes(&bogus).unwrap_err();
        assert!(
            matches!(&e, IndexError::Invalid(m) if m.contains("\"bogus_kind\" is not a fault kind")),
            "{e:?}"
        );
        let mut newer = b;
        newer[7] = FORMAT + 1;
        assert_eq!(
            SignatureIndex::from_bytes(&newer).unwrap_err(),
            IndexError::Format(FORMAT + 1)
        );
    }
}
