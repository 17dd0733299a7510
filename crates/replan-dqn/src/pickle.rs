//! A minimal pickle reader for torch state dicts (`archive/data.pkl` in a `.pth` zip).
//!
//! It runs the pickle stack machine over the opcodes torch's `save` emits (protocols 2-4),
//! understands `torch._utils._rebuild_tensor_v2` with a persistent-id storage reference, and
//! treats every other callable as an opaque object. No code is executed.

use std::collections::HashMap;

/// A tensor reference found in the pickle.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TensorRef {
    /// Storage class name, e.g. `FloatStorage`.
    pub storage_type: String,
    /// Storage key: the entry `data/<key>` of the archive.
    pub storage_key: String,
    /// Offset into the storage, in elements.
    pub offset: usize,
    pub shape: Vec<usize>,
    pub stride: Vec<usize>,
}

#[derive(Debug, Clone, PartialEq)]
enum V {
    Mark,
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Tuple(Vec<V>),
    List(Vec<V>),
    Dict(Vec<(V, V)>),
    Global(String, String),
    PersId(Box<V>),
    Tensor(TensorRef),
    Obj(String),
}

struct Rd<'a> {
    b: &'a [u8],
    i: usize,
}

impl Rd<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.i + n > self.b.len() {
            return Err("unexpected end of pickle".into());
        }
        let s = &self.b[self.i..self.i + n];
        self.i += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn line(&mut self) -> Result<String, String> {
        let start = self.i;
        while self.i < self.b.len() && self.b[self.i] != b'\n' {
            self.i += 1;
        }
        let s = String::from_utf8_lossy(&self.b[start..self.i]).into_owned();
        self.take(1)?;
        Ok(s)
    }
    fn string(&mut self, n: usize) -> Result<String, String> {
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| "invalid utf-8 in pickle string".to_string())
    }
}

fn as_usize_vec(v: &V) -> Result<Vec<usize>, String> {
    match v {
        V::Tuple(xs) | V::List(xs) => xs
            .iter()
            .map(|x| match x {
                V::Int(k) if *k >= 0 => Ok(*k as usize),
                _ => Err("non-integer in shape/stride".to_string()),
            })
            .collect(),
        _ => Err("shape/stride is not a tuple".into()),
    }
}

fn rebuild_tensor(args: V) -> Result<V, String> {
    let V::Tuple(a) = args else {
        return Err("_rebuild_tensor_v2 args are not a tuple".into());
    };
    if a.len() < 4 {
        return Err("_rebuild_tensor_v2 with fewer than 4 args".into());
    }
    let V::PersId(pid) = &a[0] else {
        return Err("tensor storage is not a persistent id".into());
    };
    let V::Tuple(p) = pid.as_ref() else {
        return Err("persistent id is not a tuple".into());
    };
    let (storage_type, storage_key) = match (p.get(1), p.get(2)) {
        (Some(V::Global(_, t)), Some(V::Str(k))) => (t.clone(), k.clone()),
        _ => return Err("unexpected persistent id layout".into()),
    };
    let V::Int(offset) = a[1] else {
        return Err("storage offset is not an int".into());
    };
    Ok(V::Tensor(TensorRef {
        storage_type,
        storage_key,
        offset: usize::try_from(offset).map_err(|_| "negative storage offset")?,
        shape: as_usize_vec(&a[2])?,
        stride: as_usize_vec(&a[3])?,
    }))
}

/// Parses a state-dict pickle into (key, tensor) pairs in pickle order.
pub(crate) fn parse_state_dict(bytes: &[u8]) -> Result<Vec<(String, TensorRef)>, String> {
    let mut r = Rd { b: bytes, i: 0 };
    let mut st: Vec<V> = Vec::new();
    let mut memo: HashMap<u32, V> = HashMap::new();
    let pop = |st: &mut Vec<V>| st.pop().ok_or_else(|| "pickle stack underflow".to_string());
    fn pop_mark(st: &mut Vec<V>) -> Result<Vec<V>, String> {
        let k = st
            .iter()
            .rposition(|v| *v == V::Mark)
            .ok_or("MARK not found")?;
        let items = st.split_off(k + 1);
        st.pop();
        Ok(items)
    }
    loop {
        let op = r.u8()?;
        match op {
            0x80 => {
                r.u8()?;
            }
            0x95 => {
                r.take(8)?;
            }
            b'c' => {
                let m = r.line()?;
                let n = r.line()?;
                st.push(V::Global(m, n));
            }
            0x93 => {
                let n = pop(&mut st)?;
                let m = pop(&mut st)?;
                match (m, n) {
                    (V::Str(m), V::Str(n)) => st.push(V::Global(m, n)),
                    _ => return Err("STACK_GLOBAL without strings".into()),
                }
            }
            b'q' => {
                let k = u32::from(r.u8()?);
                memo.insert(k, st.last().cloned().ok_or("BINPUT on empty stack")?);
            }
            b'r' => {
                let k = r.u32()?;
                memo.insert(k, st.last().cloned().ok_or("LONG_BINPUT on empty stack")?);
            }
            0x94 => {
                let k = memo.len() as u32;
                memo.insert(k, st.last().cloned().ok_or("MEMOIZE on empty stack")?);
            }
            b'h' => {
                let k = u32::from(r.u8()?);
                st.push(memo.get(&k).cloned().ok_or("BINGET of unknown memo")?);
            }
            b'j' => {
                let k = r.u32()?;
                st.push(memo.get(&k).cloned().ok_or("LONG_BINGET of unknown memo")?);
            }
            b')' => st.push(V::Tuple(Vec::new())),
            b']' => st.push(V::List(Vec::new())),
            b'}' => st.push(V::Dict(Vec::new())),
            b'(' => st.push(V::Mark),
            b'X' => {
                let n = r.u32()? as usize;
                st.push(V::Str(r.string(n)?));
            }
            0x8c => {
                let n = usize::from(r.u8()?);
                st.push(V::Str(r.string(n)?));
            }
            b'T' => {
                let n = r.u32()? as usize;
                st.push(V::Str(r.string(n)?));
            }
            b'U' => {
                let n = usize::from(r.u8()?);
                st.push(V::Str(r.string(n)?));
            }
            b'K' => st.push(V::Int(i64::from(r.u8()?))),
            b'M' => {
                let b = r.take(2)?;
                st.push(V::Int(i64::from(u16::from_le_bytes([b[0], b[1]]))));
            }
            b'J' => st.push(V::Int(i64::from(r.u32()? as i32))),
            0x8a => {
                let n = usize::from(r.u8()?);
                let b = r.take(n)?;
                if n > 8 {
                    return Err("LONG1 wider than 64 bits".into());
                }
                let mut v: i64 = 0;
                for (k, &x) in b.iter().enumerate() {
                    v |= i64::from(x) << (8 * k);
                }
                if n > 0 && n < 8 && b[n - 1] & 0x80 != 0 {
                    v -= 1i64 << (8 * n);
                }
                st.push(V::Int(v));
            }
            b'G' => st.push(V::Float(f64::from_be_bytes(
                r.take(8)?.try_into().expect("8"),
            ))),
            b't' => {
                let items = pop_mark(&mut st)?;
                st.push(V::Tuple(items));
            }
            0x85 => {
                let a = pop(&mut st)?;
                st.push(V::Tuple(vec![a]));
            }
            0x86 => {
                let b = pop(&mut st)?;
                let a = pop(&mut st)?;
                st.push(V::Tuple(vec![a, b]));
            }
            0x87 => {
                let c = pop(&mut st)?;
                let b = pop(&mut st)?;
                let a = pop(&mut st)?;
                st.push(V::Tuple(vec![a, b, c]));
            }
            0x88 => st.push(V::Bool(true)),
            0x89 => st.push(V::Bool(false)),
            b'N' => st.push(V::None),
            b'Q' => {
                let pid = pop(&mut st)?;
                st.push(V::PersId(Box::new(pid)));
            }
            b'R' => {
                let args = pop(&mut st)?;
                let f = pop(&mut st)?;
                let v = match &f {
                    V::Global(m, n) if m == "torch._utils" && n == "_rebuild_tensor_v2" => {
                        rebuild_tensor(args)?
                    }
                    V::Global(m, n) if m == "collections" && n == "OrderedDict" => {
                        V::Dict(Vec::new())
                    }
                    V::Global(m, n) => V::Obj(format!("{m}.{n}")),
                    _ => V::Obj("?".into()),
                };
                st.push(v);
            }
            b'b' => {
                pop(&mut st)?; // BUILD: the state (e.g. `_metadata`) is not needed
            }
            b's' => {
                let v = pop(&mut st)?;
                let k = pop(&mut st)?;
                match st.last_mut() {
                    Some(V::Dict(d)) => d.push((k, v)),
                    Some(_) => {}
                    None => return Err("SETITEM on empty stack".into()),
                }
            }
            b'u' => {
                let items = pop_mark(&mut st)?;
                if items.len() % 2 != 0 {
                    return Err("SETITEMS with an odd item count".into());
                }
                if let Some(V::Dict(d)) = st.last_mut() {
                    let mut it = items.into_iter();
                    while let (Some(k), Some(v)) = (it.next(), it.next()) {
                        d.push((k, v));
                    }
                }
            }
            b'a' => {
                let v = pop(&mut st)?;
                if let Some(V::List(l)) = st.last_mut() {
                    l.push(v);
                }
            }
            b'e' => {
                let items = pop_mark(&mut st)?;
                if let Some(V::List(l)) = st.last_mut() {
                    l.extend(items);
                }
            }
            b'.' => break,
            other => {
                return Err(format!(
                    "unsupported pickle opcode 0x{other:02x} at byte {}",
                    r.i - 1
                ));
            }
        }
    }
    let Some(V::Dict(d)) = st.pop() else {
        return Err("the pickle does not hold a dict".into());
    };
    Ok(d.into_iter()
        .filter_map(|(k, v)| match (k, v) {
            (V::Str(k), V::Tensor(t)) => Some((k, t)),
            _ => None,
        })
        .collect())
}

/// Writes a protocol-2 pickle of an `OrderedDict` of `FloatStorage` tensors, the way torch does
/// (used by tests to build fixture `.pth` files). Entries: (key, storage key, shape).
pub fn write_state_dict(entries: &[(&str, &str, &[usize])]) -> Vec<u8> {
    let mut o = vec![0x80, 2];
    let glob = |o: &mut Vec<u8>, m: &str, n: &str| {
        o.push(b'c');
        o.extend_from_slice(format!("{m}\n{n}\n").as_bytes());
    };
    let ustr = |o: &mut Vec<u8>, s: &str| {
        o.push(b'X');
        o.extend_from_slice(&(s.len() as u32).to_le_bytes());
        o.extend_from_slice(s.as_bytes());
    };
    let int = |o: &mut Vec<u8>, v: usize| {
        o.push(b'J');
        o.extend_from_slice(&(v as i32).to_le_bytes());
    };
    glob(&mut o, "collections", "OrderedDict");
    o.extend_from_slice(b")R(");
    for (key, skey, shape) in entries {
        ustr(&mut o, key);
        glob(&mut o, "torch._utils", "_rebuild_tensor_v2");
        o.extend_from_slice(b"((");
        ustr(&mut o, "storage");
        glob(&mut o, "torch", "FloatStorage");
        ustr(&mut o, skey);
        ustr(&mut o, "cpu");
        int(&mut o, shape.iter().product());
        o.extend_from_slice(b"tQ");
        int(&mut o, 0);
        o.push(b'(');
        for &s in shape.iter() {
            int(&mut o, s);
        }
        o.push(b't');
        o.push(b'(');
        let mut stride = vec![1usize; shape.len()];
        for k in (0..shape.len().saturating_sub(1)).rev() {
            stride[k] = stride[k + 1] * shape[k + 1];
        }
        for s in stride {
            int(&mut o, s);
        }
        o.push(b't');
        o.push(0x89);
        glob(&mut o, "collections", "OrderedDict");
        o.extend_from_slice(b")Rt");
        o.push(b'R');
    }
    o.push(b'u');
    o.push(b'.');
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_of_the_fixture_writer() {
        let p = write_state_dict(&[("a.weight", "0", &[3, 2]), ("a.bias", "1", &[3])]);
        let d = parse_state_dict(&p).unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(d[0].0, "a.weight");
        assert_eq!(d[0].1.shape, vec![3, 2]);
        assert_eq!(d[0].1.stride, vec![2, 1]);
        assert_eq!(d[1].1.storage_key, "1");
        assert_eq!(d[1].1.storage_type, "FloatStorage");
        assert!(parse_state_dict(&p[..p.len() - 3]).is_err());
        assert!(
            parse_state_dict(b"\x80\x02\xff")
                .unwrap_err()
                .contains("0xff")
        );
    }
}
