//! NumPy `.npy` files that hold one pickled Python `dict`, the way
//! `np.save(path, {...})` writes a dict, and `np.load(path, allow_pickle=True).item()`
//! reads it back.
//!
//! A file is the `.npy` v1.0 header of a 0-d object array followed by a pickle of
//! that array:
//!
//! 1. **Header** ([`header`], 128 bytes): the magic `\x93NUMPY`, the version bytes
//!    `1, 0`, the length of the text that follows as a little-endian `u16` (118), and
//!    the text `{'descr': '|O', 'fortran_order': False, 'shape': (), }` padded with
//!    spaces and ended by `\n` so that the whole header is a multiple of 64 bytes (the
//!    format's alignment rule). `descr '|O'` with `shape ()` says "one Python object,
//!    pickled"; these are the bytes `np.save` itself writes for a dict.
//! 2. **Pickle** (protocol 3, readable by every Python 3): the 0-d object array
//!    rebuilt as NumPy pickles arrays,
//!    `numpy.core.multiarray._reconstruct(numpy.ndarray, (0,), b'b')` then
//!    `__setstate__((1, (), numpy.dtype('O8', False, True), False, [the dict]))`,
//!    the dtype itself built with its state `(3, '|', None, None, None, -1, -1, 63)`.
//!    The dict's values are [`PyValue`]s: a `str`, a `float`, or a float64 vector,
//!    a 1-d array rebuilt the same way with dtype `'f8'` (state
//!    `(3, '<', None, None, None, -1, -1, 0)`, little-endian) and its raw bytes.
//!
//! The module `numpy.core.multiarray` is the name NumPy 1.x pickles with; NumPy 2.x
//! keeps it importable, without a warning, for exactly such old pickles (NumPy 2
//! itself writes `numpy._core.multiarray`, which NumPy before 1.26 lacks), so these
//! files load in NumPy ≥ 1.20 and 2.x alike. Nothing is memoised: the pickle only
//! pushes, builds and stops, so no memo opcodes are needed.

/// A value of the pickled dict.
#[derive(Debug, Clone, PartialEq)]
pub enum PyValue {
    /// A Python `str` (UTF-8).
    Str(String),
    /// A Python `float`.
    Float(f64),
    /// A 1-d NumPy array of dtype float64.
    Array(Vec<f64>),
}

/// The `.npy` v1.0 header of a 0-d object array: 128 bytes, see the module docs.
pub fn header() -> Vec<u8> {
    const DICT: &str = "{'descr': '|O', 'fortran_order': False, 'shape': (), }";
    // magic (6) + version (2) + length (2) + text, text ending in '\n'.
    let unpadded = 10 + DICT.len() + 1;
    let total = unpadded.div_ceil(64) * 64;
    let text_len = total - 10;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(text_len as u16).to_le_bytes());
    out.extend_from_slice(DICT.as_bytes());
    out.resize(total - 1, b' ');
    out.push(b'\n');
    out
}

/// The whole `.npy` file of the dict `entries` (keys as Python `str`, in this order).
pub fn dict_npy(entries: &[(&str, PyValue)]) -> Vec<u8> {
    let mut out = header();
    out.extend(pickle_dict(entries));
    out
}

/// Pickle opcodes used (protocol 3; see Python's `pickletools`).
mod op {
    pub const PROTO: u8 = 0x80;
    pub const GLOBAL: u8 = b'c';
    pub const MARK: u8 = b'(';
    pub const TUPLE: u8 = b't';
    pub const TUPLE1: u8 = 0x85;
    pub const TUPLE3: u8 = 0x87;
    pub const EMPTY_TUPLE: u8 = b')';
    pub const EMPTY_LIST: u8 = b']';
    pub const EMPTY_DICT: u8 = b'}';
    pub const APPEND: u8 = b'a';
    pub const SETITEMS: u8 = b'u';
    pub const REDUCE: u8 = b'R';
    pub const BUILD: u8 = b'b';
    pub const NONE: u8 = b'N';
    pub const NEWTRUE: u8 = 0x88;
    pub const NEWFALSE: u8 = 0x89;
    pub const BININT: u8 = b'J';
    pub const BINFLOAT: u8 = b'G';
    pub const BINUNICODE: u8 = b'X';
    pub const BINBYTES: u8 = b'B';
    pub const STOP: u8 = b'.';
}

/// A pickle (protocol 3) of the 0-d object array holding the dict `entries`.
fn pickle_dict(entries: &[(&str, PyValue)]) -> Vec<u8> {
    let mut p = Pickle(vec![op::PROTO, 3]);
    p.empty_array();
    p.0.push(op::MARK); // the array's state tuple
    p.int(1);
    p.0.push(op::EMPTY_TUPLE); // shape ()
    p.dtype("O8", "|", 63);
    p.0.push(op::NEWFALSE); // not Fortran order
    p.0.extend([op::EMPTY_LIST, op::EMPTY_DICT, op::MARK]);
    for (key, value) in entries {
        p.str(key);
        match value {
            PyValue::Str(s) => p.str(s),
            PyValue::Float(x) => {
                p.0.push(op::BINFLOAT);
                p.0.extend(x.to_be_bytes());
            }
            PyValue::Array(v) => p.f64_array(v),
        }
    }
    p.0.extend([op::SETITEMS, op::APPEND, op::TUPLE, op::BUILD, op::STOP]);
    p.0
}

/// A pickle being written.
struct Pickle(Vec<u8>);

impl Pickle {
    fn global(&mut self, module: &str, name: &str) {
        self.0.push(op::GLOBAL);
        self.0.extend(format!("{module}\n{name}\n").bytes());
    }

    fn int(&mut self, i: i32) {
        self.0.push(op::BININT);
        self.0.extend(i.to_le_bytes());
    }

    fn str(&mut self, s: &str) {
        self.0.push(op::BINUNICODE);
        self.0.extend((s.len() as u32).to_le_bytes());
        self.0.extend(s.as_bytes());
    }

    fn bytes(&mut self, b: &[u8]) {
        self.0.push(op::BINBYTES);
        self.0.extend((b.len() as u32).to_le_bytes());
        self.0.extend(b);
    }

    /// `_reconstruct(ndarray, (0,), b'b')`: an empty array awaiting its state.
    fn empty_array(&mut self) {
        self.global("numpy.core.multiarray", "_reconstruct");
        self.global("numpy", "ndarray");
        self.int(0);
        self.0.push(op::TUPLE1);
        self.bytes(b"b");
        self.0.extend([op::TUPLE3, op::REDUCE]);
    }

    /// `dtype(code, False, True)` with its state `(3, order, None, None, None, -1, -1, flags)`.
    fn dtype(&mut self, code: &str, order: &str, flags: i32) {
        self.global("numpy", "dtype");
        self.str(code);
        self.0
            .extend([op::NEWFALSE, op::NEWTRUE, op::TUPLE3, op::REDUCE, op::MARK]);
        self.int(3);
        self.str(order);
        self.0.extend([op::NONE, op::NONE, op::NONE]);
        self.int(-1);
        self.int(-1);
        self.int(flags);
        self.0.extend([op::TUPLE, op::BUILD]);
    }

    /// A 1-d float64 array of `values`.
    fn f64_array(&mut self, values: &[f64]) {
        self.empty_array();
        self.0.push(op::MARK);
        self.int(1);
        self.int(values.len() as i32);
        self.0.push(op::TUPLE1);
        self.dtype("f8", "<", 0);
        self.0.push(op::NEWFALSE);
        let raw: Vec<u8> = values.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.bytes(&raw);
        self.0.extend([op::TUPLE, op::BUILD]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_what_np_save_writes_for_a_dict() {
        let mut expected = b"\x93NUMPY\x01\x00\x76\x00".to_vec();
        expected.extend(b"{'descr': '|O', 'fortran_order': False, 'shape': (), }");
        expected.extend([b' '; 63]);
        expected.push(b'\n');
        assert_eq!(expected.len(), 128);
        assert_eq!(header(), expected);
    }

    #[test]
    fn the_pickle_starts_ends_and_holds_the_values() {
        let file = dict_npy(&[
            ("obj_path", PyValue::Str("/tmp/ball".into())),
            ("obj_scale", PyValue::Float(1.0)),
            ("v", PyValue::Array(vec![1.0, -2.5])),
        ]);
        let pickle = &file[128..];
        assert_eq!(&pickle[..2], &[0x80, 3]);
        assert!(pickle.starts_with(b"\x80\x03cnumpy.core.multiarray\n_reconstruct\n"));
        assert!(pickle.ends_with(b"uatb."));
        let find = |needle: &[u8]| pickle.windows(needle.len()).any(|w| w == needle);
        assert!(find(b"X\x08\x00\x00\x00obj_pathX\x09\x00\x00\x00/tmp/ball"));
        assert!(find(&[&[b'G'][..], &1.0f64.to_be_bytes()].concat()));
        let raw: Vec<u8> = [1.0f64, -2.5]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        assert!(find(&[&b"B\x10\x00\x00\x00"[..], &raw].concat()));
    }
}
