//! The binary form of a serialized FMU state's parts: [`Persist`], which the generated
//! `Variables`, each model and the parts of a model's state implement, over little-endian
//! [`Writer`] and [`Reader`]. The layout around them is [`fmu_state`](crate::fmi::fmu_state)'s.

/// A value that writes itself to a serialized FMU state and reads itself back: the generated
/// `Variables`, each model, and the parts of a model's internal state.
pub trait Persist: Sized {
    fn save(&self, w: &mut Writer);

    /// What `save` wrote; `Err` names a value that is missing or that the type cannot hold
    /// (e.g. a non-finite state).
    fn load(r: &mut Reader) -> Result<Self, String>;
}

/// Appends little-endian numbers to a byte vector.
#[derive(Debug, Default)]
pub struct Writer {
    bytes: Vec<u8>,
}

impl Writer {
    pub fn f64(&mut self, x: f64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }

    pub fn f64s(&mut self, xs: &[f64]) {
        for x in xs {
            self.f64(*x);
        }
    }

    pub fn i32(&mut self, x: i32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }

    pub fn u32(&mut self, x: u32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }

    pub fn u64(&mut self, x: u64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }

    pub fn u8(&mut self, x: u8) {
        self.bytes.push(x);
    }

    /// One byte, 0 or 1.
    pub fn bool(&mut self, x: bool) {
        self.u8(u8::from(x));
    }

    pub fn raw(&mut self, bytes: &[u8]) {
        self.bytes.extend_from_slice(bytes);
    }

    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// The bytes written so far.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }

    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

/// Reads what a [`Writer`] wrote; every read names the value, for the message when it is missing
/// or invalid.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, pos: 0 }
    }

    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// Bytes read so far.
    pub fn position(&self) -> usize {
        self.pos
    }

    pub fn raw(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if self.remaining() < n {
            return Err(format!(
                "the data end after {} bytes, before {what} ({n} bytes)",
                self.bytes.len()
            ));
        }
        let bytes = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(bytes)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], String> {
        let bytes = self.raw(N, what)?;
        Ok(bytes.try_into().expect("raw returned N bytes"))
    }

    /// Any f64, NaN and infinities included.
    pub fn f64(&mut self, what: &str) -> Result<f64, String> {
        self.array(what).map(f64::from_le_bytes)
    }

    /// A finite f64.
    pub fn finite(&mut self, what: &str) -> Result<f64, String> {
        let x = self.f64(what)?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("{what} = {x} is not finite"))
        }
    }

    /// `N` finite f64.
    pub fn finite_array<const N: usize>(&mut self, what: &str) -> Result<[f64; N], String> {
        let mut xs = [0.0; N];
        for (i, x) in xs.iter_mut().enumerate() {
            *x = self.finite(&format!("{what}[{i}]"))?;
        }
        Ok(xs)
    }

    pub fn i32(&mut self, what: &str) -> Result<i32, String> {
        self.array(what).map(i32::from_le_bytes)
    }

    pub fn u32(&mut self, what: &str) -> Result<u32, String> {
        self.array(what).map(u32::from_le_bytes)
    }

    pub fn u64(&mut self, what: &str) -> Result<u64, String> {
        self.array(what).map(u64::from_le_bytes)
    }

    pub fn u8(&mut self, what: &str) -> Result<u8, String> {
        self.array::<1>(what).map(|[b]| b)
    }

    /// One byte that must be 0 or 1.
    pub fn bool(&mut self, what: &str) -> Result<bool, String> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("{what} = {b} is not a Boolean (0 or 1)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_bit_for_bit() {
        let mut w = Writer::default();
        w.f64(-0.0);
        w.f64(f64::NAN);
        w.f64(1e-310);
        w.i32(-7);
        w.u64(u64::MAX);
        w.bool(true);
        let bytes = w.into_bytes();
        assert_eq!(bytes.len(), 8 * 3 + 4 + 8 + 1);
        let mut r = Reader::new(&bytes);
        assert_eq!(r.f64("a").unwrap().to_bits(), (-0.0f64).to_bits());
        assert!(r.finite("b").unwrap_err().contains("b = NaN is not finite"));
        assert_eq!(r.f64("c").unwrap(), 1e-310);
        assert_eq!(r.i32("d").unwrap(), -7);
        assert_eq!(r.u64("e").unwrap(), u64::MAX);
        assert!(r.bool("f").unwrap());
        assert_eq!(r.remaining(), 0);
        assert!(r.u8("g").unwrap_err().contains("before g"));
        assert!(
            Reader::new(&[2])
                .bool("h")
                .unwrap_err()
                .contains("not a Boolean")
        );
    }
}
