//! Message encodings: ROS 2 CDR (per sample and per block) and JSON, their schemas, and the
//! decoders the reader builds from a channel's schema.

use crate::model::{FieldNames, BLOCK_RATE_FIELD};

/// CDR encapsulation header: representation identifier CDR_LE (0x0001), options 0.
pub(crate) const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// The `ros2msg` text of the per-sample message.
pub(crate) fn cdr_sample_schema(fields: &FieldNames) -> String {
    format!(
        "# Three-phase line currents, one sample, amperes.\nfloat64 {}\nfloat64 {}\nfloat64 {}\n",
        fields.ia, fields.ib, fields.ic
    )
}

/// The `ros2msg` text of the per-sample message with phase voltages.
pub(crate) fn cdr_voltage_schema(fields: &FieldNames) -> String {
    let [va, vb, vc] = crate::model::VOLTAGE_FIELDS;
    format!(
        "# Three-phase line currents (A) and phase voltages (V), one sample.\nfloat64 {}\nfloat64 {}\nfloat64 {}\nfloat64 {va}\nfloat64 {vb}\nfloat64 {vc}\n",
        fields.ia, fields.ib, fields.ic
    )
}

/// One per-sample CDR message with voltages: the header and six float64.
#[inline(always)]
pub(crate) fn encode_cdr_sample6(v: [f64; 6]) -> [u8; 52] {
    let mut out = [0u8; 52];
    out[..4].copy_from_slice(&CDR_LE_HEADER);
    for (slot, x) in out[4..].chunks_exact_mut(8).zip(v) {
        slot.copy_from_slice(&x.to_le_bytes());
    }
    out
}

/// The `ros2msg` text of the block message.
pub(crate) fn cdr_block_schema(fields: &FieldNames) -> String {
    format!(
        "# A block of uniformly sampled three-phase line currents, amperes.\n# Sample j is at the message log time + j / sample_rate_hz.\nfloat64 {BLOCK_RATE_FIELD}\nfloat64[] {}\nfloat64[] {}\nfloat64[] {}\n",
        fields.ia, fields.ib, fields.ic
    )
}

/// The `jsonschema` of the per-sample JSON message.
pub(crate) fn json_schema(fields: &FieldNames) -> String {
    let prop = |phase: &str| serde_json::json!({"type": "number", "description": format!("phase {phase} line current, A")});
    let mut properties = serde_json::Map::new();
    properties.insert(fields.ia.clone(), prop("a"));
    properties.insert(fields.ib.clone(), prop("b"));
    properties.insert(fields.ic.clone(), prop("c"));
    serde_json::json!({
        "title": crate::model::JSON_SCHEMA_NAME,
        "type": "object",
        "properties": properties,
        "required": [fields.ia, fields.ib, fields.ic],
    })
    .to_string()
}

/// One per-sample CDR message: the little-endian header and `ia, ib, ic` as float64.
#[inline(always)]
pub(crate) fn encode_cdr_sample(v: [f64; 3]) -> [u8; 28] {
    let mut out = [0u8; 28];
    out[..4].copy_from_slice(&CDR_LE_HEADER);
    for (slot, x) in out[4..].chunks_exact_mut(8).zip(v) {
        slot.copy_from_slice(&x.to_le_bytes());
    }
    out
}

/// Writes one block message into `out` (cleared first). Offsets are relative to the end of
/// the encapsulation header: rate at 0, then per phase a u32 length (4-aligned) and the
/// float64 elements (8-aligned).
pub(crate) fn encode_cdr_block(out: &mut Vec<u8>, rate_hz: f64, phases: [&[f64]; 3]) {
    out.clear();
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&rate_hz.to_le_bytes());
    for phase in phases {
        // Position relative to the payload start is a multiple of 8 here.
        out.extend_from_slice(&(phase.len() as u32).to_le_bytes());
        out.extend_from_slice(&[0u8; 4]); // pad to 8 for the float64 elements
        for v in phase {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// JSON object keys, quoted and escaped once.
#[derive(Debug, Clone)]
pub(crate) struct JsonKeys([String; 3]);

impl JsonKeys {
    pub(crate) fn new(fields: &FieldNames) -> Self {
        let q = |s: &str| serde_json::to_string(s).unwrap_or_else(|_| format!("\"{s}\""));
        Self([q(&fields.ia), q(&fields.ib), q(&fields.ic)])
    }
}

/// Writes one per-sample JSON message into `out` (cleared first). Values must be finite
/// (JSON has no NaN); the shortest representation that round-trips is used.
pub(crate) fn encode_json_sample(out: &mut Vec<u8>, keys: &JsonKeys, values: [f64; 3]) {
    out.clear();
    out.push(b'{');
    for (i, (key, v)) in keys.0.iter().zip(values).enumerate() {
        if i > 0 {
            out.push(b',');
        }
        out.extend_from_slice(key.as_bytes());
        out.push(b':');
        // serde_json writes finite f64 with ryu: shortest round-trip form.
        let _ = serde_json::to_writer(&mut *out, &v);
    }
    out.push(b'}');
}

/// A ROS 2 primitive type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Prim {
    Bool,
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Prim {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "bool" => Prim::Bool,
            "int8" => Prim::I8,
            "uint8" | "byte" | "char" => Prim::U8,
            "int16" => Prim::I16,
            "uint16" => Prim::U16,
            "int32" => Prim::I32,
            "uint32" => Prim::U32,
            "int64" => Prim::I64,
            "uint64" => Prim::U64,
            "float32" => Prim::F32,
            "float64" => Prim::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Prim::Bool | Prim::I8 | Prim::U8 => 1,
            Prim::I16 | Prim::U16 => 2,
            Prim::I32 | Prim::U32 | Prim::F32 => 4,
            Prim::I64 | Prim::U64 | Prim::F64 => 8,
        }
    }
}

/// A field type the decoder can walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Prim(Prim),
    Array(Prim, usize),
    Seq(Prim),
    Str,
}

#[derive(Debug, Clone)]
struct Field {
    name: String,
    kind: Kind,
}

/// Parses the top-level fields of a `ros2msg` definition (comments, constants and default
/// values are skipped; nested message types are refused with a reason).
fn parse_ros2msg(text: &str) -> Result<Vec<Field>, String> {
    let mut fields = Vec::new();
    for raw in text.lines() {
        if raw.starts_with("===") {
            break; // dependent type definitions follow
        }
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut tokens = line.split_whitespace();
        let (Some(ty), Some(name)) = (tokens.next(), tokens.next()) else {
            return Err(format!("cannot parse schema line `{line}`"));
        };
        if name.contains('=') || tokens.clone().next().is_some_and(|t| t.starts_with('=')) {
            continue; // a constant
        }
        let kind = parse_type(ty).ok_or_else(|| {
            format!("field `{name}` has type `{ty}`, which this reader does not decode (primitives, arrays of primitives and strings only)")
        })?;
        fields.push(Field {
            name: name.to_owned(),
            kind,
        });
    }
    Ok(fields)
}

fn parse_type(ty: &str) -> Option<Kind> {
    if ty == "string" || ty.starts_with("string<=") {
        return Some(Kind::Str);
    }
    match ty.split_once('[') {
        None => Prim::parse(ty).map(Kind::Prim),
        Some((base, rest)) => {
            let prim = Prim::parse(base)?;
            let inner = rest.strip_suffix(']')?;
            if inner.is_empty() || inner.starts_with("<=") {
                Some(Kind::Seq(prim))
            } else {
                let n: usize = inner.parse().ok()?;
                (n <= 1 << 20).then_some(Kind::Array(prim, n))
            }
        }
    }
}

/// Where the current fields sit in one CDR message.
#[derive(Debug, Clone, Copy)]
enum Slot {
    /// A scalar at this payload offset.
    Scalar { offset: usize, prim: Prim },
    /// A sequence: elements start at `offset`, `len` of them.
    Seq {
        offset: usize,
        len: usize,
        prim: Prim,
    },
}

/// A decoder built once per channel from its schema.
#[derive(Debug, Clone)]
pub(crate) enum Decoder {
    /// Per-sample CDR.
    Cdr(CdrPlan),
    /// Block CDR: a rate and three sequences.
    Block(CdrPlan),
    /// Per-sample JSON with these field names.
    Json([String; 3]),
}

/// Field list plus the indices of the fields the reader needs.
#[derive(Debug, Clone)]
pub(crate) struct CdrPlan {
    fields: Vec<Field>,
    /// Indices of ia, ib, ic in `fields`.
    phases: [usize; 3],
    /// Index of the rate field (block only).
    rate: Option<usize>,
    /// Payload offsets of the three phases when every earlier field has a fixed size.
    fixed: Option<[(usize, Prim); 3]>,
    /// Minimum payload size for the fixed offsets.
    fixed_len: usize,
}

impl Decoder {
    /// Builds the decoder for a channel, or says why the channel cannot hold currents.
    ///
    /// `schema` is `(name, encoding, data)`, `None` for a schemaless channel.
    pub(crate) fn for_channel(
        schema: Option<(&str, &str, &[u8])>,
        message_encoding: &str,
        names: &FieldNames,
    ) -> Result<Self, String> {
        match (schema, message_encoding) {
            (Some((_, "ros2msg", data)), "cdr") => {
                let text = std::str::from_utf8(data)
                    .map_err(|_| "the ros2msg schema is not UTF-8 text".to_owned())?;
                let fields = parse_ros2msg(text)?;
                Self::cdr_plan(fields, names)
            }
            (Some((_, "ros2msg", _)), other) => Err(format!(
                "schema encoding ros2msg needs message encoding cdr, not `{other}`"
            )),
            (Some((_, "jsonschema", data)), "json") => {
                check_json_schema(data, names)?;
                Ok(Decoder::Json(owned_names(names)))
            }
            (None, "json") => Ok(Decoder::Json(owned_names(names))),
            (None, other) => Err(format!(
                "schemaless channel with message encoding `{other}` (only schemaless json is read)"
            )),
            (Some((_, encoding, _)), message) => Err(format!(
                "schema encoding `{encoding}` with message encoding `{message}` is not read (use ros2msg + cdr or jsonschema + json)"
            )),
        }
    }

    fn cdr_plan(fields: Vec<Field>, names: &FieldNames) -> Result<Self, String> {
        let find = |name: &str| fields.iter().position(|f| f.name == name);
        let mut phases = [0usize; 3];
        for (slot, name) in phases.iter_mut().zip(names.as_array()) {
            *slot = find(name).ok_or_else(|| {
                let present: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
                format!(
                    "the schema has no field `{name}` (missing phase); its fields: {}",
                    present.join(", ")
                )
            })?;
        }
        let kinds = phases.map(|i| fields[i].kind);
        let float = |p: Prim| matches!(p, Prim::F64 | Prim::F32);
        if kinds
            .iter()
            .all(|k| matches!(k, Kind::Prim(p) if float(*p)))
        {
            // Per-sample: fixed offsets when every field up to the last phase is fixed size.
            let last = phases.iter().copied().max().unwrap_or(0);
            let mut pos = 0usize;
            let mut offsets = vec![None; fields.len()];
            let mut fixed = true;
            for (i, field) in fields.iter().enumerate().take(last + 1) {
                match field.kind {
                    Kind::Prim(p) => {
                        pos = align(pos, p.size());
                        offsets[i] = Some((pos, p));
                        pos += p.size();
                    }
                    Kind::Array(p, n) => {
                        pos = align(pos, p.size()) + n * p.size();
                    }
                    Kind::Seq(_) | Kind::Str => {
                        fixed = false;
                        break;
                    }
                }
            }
            let fixed = if fixed {
                let get = |i: usize| offsets[i];
                match (get(phases[0]), get(phases[1]), get(phases[2])) {
                    (Some(a), Some(b), Some(c)) => Some([a, b, c]),
                    _ => None,
                }
            } else {
                None
            };
            return Ok(Decoder::Cdr(CdrPlan {
                fields,
                phases,
                rate: None,
                fixed,
                fixed_len: pos,
            }));
        }
        if kinds.iter().all(|k| matches!(k, Kind::Seq(p) if float(*p))) {
            let rate = find(BLOCK_RATE_FIELD).ok_or_else(|| {
                format!("the phase fields are sequences (block layout) but there is no `{BLOCK_RATE_FIELD}` field")
            })?;
            if !matches!(fields[rate].kind, Kind::Prim(p) if float(p)) {
                return Err(format!("`{BLOCK_RATE_FIELD}` must be float64 or float32"));
            }
            return Ok(Decoder::Block(CdrPlan {
                fields,
                phases,
                rate: Some(rate),
                fixed: None,
                fixed_len: 0,
            }));
        }
        Err(format!(
            "fields {} must all be float64/float32 scalars (one sample per message) or all float64[]/float32[] sequences (blocks)",
            names.joined()
        ))
    }

    /// Which layout this decoder reads.
    pub(crate) fn layout(&self) -> crate::Layout {
        match self {
            Decoder::Cdr(_) => crate::Layout::Cdr,
            Decoder::Block(_) => crate::Layout::Block,
            Decoder::Json(_) => crate::Layout::Json,
        }
    }
}

fn owned_names(names: &FieldNames) -> [String; 3] {
    [names.ia.clone(), names.ib.clone(), names.ic.clone()]
}

fn check_json_schema(data: &[u8], names: &FieldNames) -> Result<(), String> {
    let schema: serde_json::Value = serde_json::from_slice(data)
        .map_err(|e| format!("the jsonschema is not valid JSON: {e}"))?;
    let props = schema
        .get("properties")
        .and_then(|p| p.as_object())
        .ok_or_else(|| "the jsonschema has no `properties` object".to_owned())?;
    for name in names.as_array() {
        let prop = props.get(name).ok_or_else(|| {
            let present: Vec<&str> = props.keys().map(String::as_str).collect();
            format!(
                "the jsonschema has no property `{name}` (missing phase); its properties: {}",
                present.join(", ")
            )
        })?;
        if let Some(ty) = prop.get("type") {
            let numeric = |t: &serde_json::Value| matches!(t.as_str(), Some("number" | "integer"));
            let ok = numeric(ty) || ty.as_array().is_some_and(|a| a.iter().any(numeric));
            if !ok {
                return Err(format!("property `{name}` has type {ty}, not number"));
            }
        }
    }
    Ok(())
}

fn align(pos: usize, to: usize) -> usize {
    pos.div_ceil(to) * to
}

fn read_prim(payload: &[u8], offset: usize, prim: Prim) -> Option<f64> {
    Some(match prim {
        Prim::F64 => f64::from_le_bytes(payload.get(offset..offset + 8)?.try_into().ok()?),
        Prim::F32 => f64::from(f32::from_le_bytes(
            payload.get(offset..offset + 4)?.try_into().ok()?,
        )),
        _ => return None,
    })
}

fn split_cdr(data: &[u8]) -> Result<&[u8], String> {
    match data.get(..4) {
        Some([0x00, 0x01, _, _]) => Ok(&data[4..]),
        Some([0x00, 0x00, _, _]) => Err("big-endian CDR is not supported".to_owned()),
        Some(h) => Err(format!("unknown CDR encapsulation header {h:02x?}")),
        None => Err(format!("{} bytes, shorter than a CDR header", data.len())),
    }
}

impl CdrPlan {
    /// Walks the message and locates the fields the reader needs.
    fn locate(&self, payload: &[u8]) -> Result<Vec<Option<Slot>>, String> {
        let short = || format!("message too short ({} payload bytes)", payload.len());
        let mut slots = vec![None; self.fields.len()];
        let mut pos = 0usize;
        let need = |pos: usize, n: usize| -> Result<(), String> {
            if pos.checked_add(n).is_some_and(|end| end <= payload.len()) {
                Ok(())
            } else {
                Err(short())
            }
        };
        let read_u32 = |pos: usize| -> Result<usize, String> {
            need(pos, 4)?;
            let bytes: [u8; 4] = payload[pos..pos + 4].try_into().map_err(|_| short())?;
            Ok(u32::from_le_bytes(bytes) as usize)
        };
        for (i, field) in self.fields.iter().enumerate() {
            match field.kind {
                Kind::Prim(p) => {
                    pos = align(pos, p.size());
                    need(pos, p.size())?;
                    slots[i] = Some(Slot::Scalar {
                        offset: pos,
                        prim: p,
                    });
                    pos += p.size();
                }
                Kind::Array(p, n) => {
                    pos = align(pos, p.size());
                    need(pos, n * p.size())?;
                    pos += n * p.size();
                }
                Kind::Seq(p) => {
                    pos = align(pos, 4);
                    let len = read_u32(pos)?;
                    pos = align(pos + 4, p.size());
                    let bytes = len.checked_mul(p.size()).ok_or_else(short)?;
                    need(pos, bytes)?;
                    slots[i] = Some(Slot::Seq {
                        offset: pos,
                        len,
                        prim: p,
                    });
                    pos += bytes;
                }
                Kind::Str => {
                    pos = align(pos, 4);
                    let len = read_u32(pos)?;
                    need(pos + 4, len)?;
                    pos += 4 + len;
                }
            }
        }
        Ok(slots)
    }
}

/// The fast path of a per-sample CDR channel: three `float64` phases at fixed offsets.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FixedF64 {
    /// Offsets of ia, ib, ic from the start of the message data (CDR header included).
    offsets: [usize; 3],
    /// Smallest message data length (CDR header included) that holds all three.
    min_len: usize,
}

impl FixedF64 {
    /// The fast path of `plan`, when its three phases are `float64` at fixed offsets.
    pub(crate) fn of(plan: &CdrPlan) -> Option<Self> {
        let fixed = plan.fixed?;
        fixed.iter().all(|f| f.1 == Prim::F64).then(|| Self {
            offsets: fixed.map(|f| f.0 + 4),
            min_len: plan.fixed_len + 4,
        })
    }

    /// Length of the message data (CDR header included) this path reads.
    pub(crate) fn min_len(&self) -> usize {
        self.min_len
    }

    /// Decodes a little-endian CDR message, or `None` when it is not the plain case (wrong
    /// header or too short); the caller then takes [`decode_cdr_sample`] for the error.
    #[inline(always)]
    pub(crate) fn decode(&self, data: &[u8]) -> Option<[f64; 3]> {
        if !self.decodes(data) {
            return None;
        }
        Some([0, 1, 2].map(|k| self.phase(data, k)))
    }

    /// Whether `data` is the plain case [`decode`](Self::decode) decodes.
    #[inline(always)]
    pub(crate) fn decodes(&self, data: &[u8]) -> bool {
        data.len() >= self.min_len && data[0] == 0x00 && data[1] == 0x01
    }

    /// Phase `k` (0, 1, 2) of a message that [`decodes`](Self::decodes).
    #[inline(always)]
    pub(crate) fn phase(&self, data: &[u8], k: usize) -> f64 {
        let o = self.offsets[k];
        let mut b = [0u8; 8];
        b.copy_from_slice(&data[o..o + 8]);
        f64::from_le_bytes(b)
    }
}

impl CdrPlan {
    /// The fixed-offset `float64` path of three other scalar fields (the voltages), when
    /// the schema has them and every field before them has a fixed size.
    pub(crate) fn fixed_f64_of(&self, names: [&str; 3]) -> Option<FixedF64> {
        let idx = names.map(|n| self.fields.iter().position(|f| f.name == n));
        let idx = [idx[0]?, idx[1]?, idx[2]?];
        let last = idx.iter().copied().max()?;
        let mut pos = 0usize;
        let mut offsets = vec![None; last + 1];
        for (i, field) in self.fields.iter().enumerate().take(last + 1) {
            match field.kind {
                Kind::Prim(p) => {
                    pos = align(pos, p.size());
                    offsets[i] = Some((pos, p));
                    pos += p.size();
                }
                Kind::Array(p, n) => pos = align(pos, p.size()) + n * p.size(),
                Kind::Seq(_) | Kind::Str => return None,
            }
        }
        let mut out = [0usize; 3];
        for (o, i) in out.iter_mut().zip(idx) {
            match offsets[i] {
                Some((at, Prim::F64)) => *o = at + 4,
                _ => return None,
            }
        }
        Some(FixedF64 {
            offsets: out,
            min_len: pos + 4,
        })
    }
}

/// Decodes one per-sample CDR message.
#[inline]
pub(crate) fn decode_cdr_sample(plan: &CdrPlan, data: &[u8]) -> Result<[f64; 3], String> {
    let payload = split_cdr(data)?;
    if let Some(fixed) = plan.fixed {
        if payload.len() >= plan.fixed_len {
            if let (Some(a), Some(b), Some(c)) = (
                read_prim(payload, fixed[0].0, fixed[0].1),
                read_prim(payload, fixed[1].0, fixed[1].1),
                read_prim(payload, fixed[2].0, fixed[2].1),
            ) {
                return Ok([a, b, c]);
            }
        }
        return Err(format!(
            "message has {} payload bytes, the schema needs {}",
            payload.len(),
            plan.fixed_len
        ));
    }
    let slots = plan.locate(payload)?;
    let mut out = [0.0; 3];
    for (o, &i) in out.iter_mut().zip(&plan.phases) {
        match slots[i] {
            Some(Slot::Scalar { offset, prim }) => {
                *o = read_prim(payload, offset, prim).ok_or("field out of range")?;
            }
            _ => return Err("phase field is not a scalar".to_owned()),
        }
    }
    Ok(out)
}

/// Decodes one block message, appending its samples to `out` (per phase); returns
/// `(rate_hz, samples)`. On `Err`, `out` may hold part of the block.
pub(crate) fn decode_cdr_block_into(
    plan: &CdrPlan,
    data: &[u8],
    out: &mut [Vec<f64>; 3],
) -> Result<(f64, usize), String> {
    let payload = split_cdr(data)?;
    let slots = plan.locate(payload)?;
    let rate = match plan.rate.and_then(|i| slots[i]) {
        Some(Slot::Scalar { offset, prim }) => {
            read_prim(payload, offset, prim).ok_or("rate out of range")?
        }
        _ => return Err(format!("no `{BLOCK_RATE_FIELD}` in the message")),
    };
    let mut seqs = [(0usize, 0usize, Prim::F64); 3];
    for (s, &i) in seqs.iter_mut().zip(&plan.phases) {
        match slots[i] {
            Some(Slot::Seq { offset, len, prim }) => *s = (offset, len, prim),
            _ => return Err("phase field is not a sequence".to_owned()),
        }
    }
    let n = seqs[0].1;
    if seqs[1].1 != n || seqs[2].1 != n {
        return Err(format!(
            "phase sequences differ in length ({}, {}, {}); a missing phase?",
            seqs[0].1, seqs[1].1, seqs[2].1
        ));
    }
    if seqs.iter().all(|s| s.2 == Prim::F64) {
        for (col, s) in out.iter_mut().zip(seqs) {
            col.extend(payload[s.0..s.0 + 8 * n].chunks_exact(8).map(|x| {
                let mut b = [0u8; 8];
                b.copy_from_slice(x);
                f64::from_le_bytes(b)
            }));
        }
    } else {
        for (col, s) in out.iter_mut().zip(seqs) {
            col.extend(
                (0..n).map(|j| read_prim(payload, s.0 + j * s.2.size(), s.2).unwrap_or(f64::NAN)),
            );
        }
    }
    Ok((rate, n))
}

/// Decodes one per-sample JSON message. `null` reads as NaN (some tools write NaN so), which
/// the reader then reports as a non-finite sample.
pub(crate) fn decode_json_sample(names: &[String; 3], data: &[u8]) -> Result<[f64; 3], String> {
    let value: serde_json::Map<String, serde_json::Value> =
        serde_json::from_slice(data).map_err(|e| format!("not a JSON object: {e}"))?;
    let mut out = [0.0; 3];
    for (o, name) in out.iter_mut().zip(names) {
        *o = match value.get(name) {
            None => return Err(format!("field `{name}` is missing (missing phase)")),
            Some(serde_json::Value::Null) => f64::NAN,
            Some(v) => v
                .as_f64()
                .ok_or_else(|| format!("field `{name}` is {v}, not a number"))?,
        };
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_offsets_follow_cdr_alignment() {
        // Independent layout: rate at payload 0..8, len at 8..12, pad, data from 16.
        let mut out = Vec::new();
        encode_cdr_block(&mut out, 10.0, [&[1.0, 2.0], &[3.0, 4.0], &[5.0, 6.0]]);
        let p = &out[4..];
        assert_eq!(u32::from_le_bytes(p[8..12].try_into().unwrap()), 2);
        assert_eq!(f64::from_le_bytes(p[16..24].try_into().unwrap()), 1.0);
        assert_eq!(u32::from_le_bytes(p[32..36].try_into().unwrap()), 2);
        assert_eq!(f64::from_le_bytes(p[40..48].try_into().unwrap()), 3.0);
        assert_eq!(out.len(), 4 + 8 + 3 * (8 + 16));
    }

    #[test]
    fn parses_ros2msg_with_comments_constants_and_defaults() {
        let f = parse_ros2msg("# c\nint32 MODE=3\nuint8 flag\nfloat64 ia 0.0 # d\nfloat32[] x\nstring s\n===\nMSG: x\nint8 y").unwrap();
        let names: Vec<_> = f.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["flag", "ia", "x", "s"]);
        assert_eq!(f[2].kind, Kind::Seq(Prim::F32));
    }

    #[test]
    fn mixed_schema_decodes_through_the_walker() {
        // uint8 flag, then float64 ia/ib/ic with alignment padding after the byte.
        let names = FieldNames::default();
        let text = "uint8 flag\nstring label\nfloat64 ia\nfloat32 ib\nfloat64 ic\n";
        let dec =
            Decoder::for_channel(Some(("t", "ros2msg", text.as_bytes())), "cdr", &names).unwrap();
        let Decoder::Cdr(plan) = dec else {
            panic!("expected per-sample")
        };
        let mut msg = CDR_LE_HEADER.to_vec();
        msg.push(7); // flag at 0
        msg.extend_from_slice(&[0; 3]); // align 4
        msg.extend_from_slice(&3u32.to_le_bytes()); // string length at 4
        msg.extend_from_slice(b"ab\0"); // 8..11
        msg.extend_from_slice(&[0; 5]); // align 8 -> 16
        msg.extend_from_slice(&1.5f64.to_le_bytes()); // 16..24
        msg.extend_from_slice(&2.5f32.to_le_bytes()); // 24..28
        msg.extend_from_slice(&[0; 4]); // align 8 -> 32
        msg.extend_from_slice(&(-3.25f64).to_le_bytes());
        assert_eq!(decode_cdr_sample(&plan, &msg).unwrap(), [1.5, 2.5, -3.25]);
    }

    #[test]
    fn missing_phase_in_schema_is_named() {
        let names = FieldNames::default();
        let err = Decoder::for_channel(
            Some(("t", "ros2msg", b"float64 ia\nfloat64 ib\n")),
            "cdr",
            &names,
        )
        .unwrap_err();
        assert!(err.contains("no field `ic`"), "{err}");
    }

    #[test]
    fn json_text_in_number_is_reported() {
        let names = [String::from("ia"), "ib".into(), "ic".into()];
        let err = decode_json_sample(&names, br#"{"ia":1,"ib":"x","ic":2}"#).unwrap_err();
        assert!(
            err.contains("`ib`") && err.contains("not a number"),
            "{err}"
        );
    }
}
