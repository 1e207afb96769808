//! SimTools / FlyPT Mover output strings: a template in which `<Axis1a>` … `<Axis6a>` stand
//! for the six actuator positions (integers 0 … 2ᴺ−1), `<NNN>` (0…255) for one literal byte,
//! and any other text for itself (reference sheet §4).
//!
//! Values are written as `binary` (⌈N/8⌉ bytes, byte order configurable), `decimal` (ASCII
//! digits, no padding) or `hex` (⌈N/4⌉ upper-case ASCII hex digits, zero-padded).
//! [`Template::encode`] never writes a value above 2ᴺ−1; [`Template::decode`] is its exact
//! inverse, for tests and `rig-test --dry-run`.

/// One piece of a template.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Token {
    /// `<AxisKa>`: the value of output axis K (0-based here, 1-based in the template).
    Axis(usize),
    /// `<NNN>` or literal text: these bytes as they are.
    Literal(Vec<u8>),
}

/// How each axis value is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    /// ⌈N/8⌉ raw bytes.
    Binary,
    /// ASCII decimal digits, no padding.
    Decimal,
    /// ⌈N/4⌉ upper-case ASCII hex digits, zero-padded.
    Hex,
}

/// Byte order of multi-byte binary values (undocumented by the controllers, §4 \[R\]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ByteOrder {
    /// Most significant byte first.
    Big,
    /// Least significant byte first.
    Little,
}

/// A parsed template with its value format.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    /// The pieces, in order.
    pub tokens: Vec<Token>,
    /// How values are written.
    pub encoding: Encoding,
    /// Bits per value N (8…24).
    pub bits: u32,
    /// Byte order of binary values.
    pub byte_order: ByteOrder,
}

/// Why a frame did not decode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// The frame ended inside the template.
    #[error("frame too short (ended at byte {0})")]
    Short(usize),
    /// A literal did not match.
    #[error("literal mismatch at byte {0}")]
    Literal(usize),
    /// An axis value was not digits of the encoding, or exceeded 2ᴺ−1.
    #[error("bad value at byte {0}")]
    Value(usize),
    /// Bytes left over after the template.
    #[error("{0} bytes after the end of the template")]
    Trailing(usize),
}

/// Parse the template text. Errors say what is wrong (the caller adds the file and field).
pub fn parse(text: &str) -> Result<Vec<Token>, String> {
    let mut tokens: Vec<Token> = Vec::new();
    let mut literal: Vec<u8> = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('<') {
        if rest[..open].contains('>') {
            return Err(format!("`>` without `<` in `{}`", &rest[..open]));
        }
        literal.extend_from_slice(&rest.as_bytes()[..open]);
        let after = &rest[open + 1..];
        let Some(close) = after.find('>') else {
            return Err(format!("`<` without `>` in `{}`", &rest[open..]));
        };
        let inner = &after[..close];
        if let Some(digits) = inner.strip_prefix("Axis").and_then(|s| s.strip_suffix('a')) {
            match digits.parse::<usize>() {
                // One digit: `<Axis01a>` is not a SimTools name.
                Ok(k @ 1..=6) if digits.len() == 1 => {
                    if !literal.is_empty() {
                        tokens.push(Token::Literal(std::mem::take(&mut literal)));
                    }
                    tokens.push(Token::Axis(k - 1));
                }
                _ => return Err(format!("`<{inner}>`: axes are <Axis1a> … <Axis6a>")),
            }
        } else if !inner.is_empty() && inner.bytes().all(|b| b.is_ascii_digit()) {
            match inner.parse::<u8>() {
                Ok(b) => literal.push(b),
                Err(_) => return Err(format!("`<{inner}>`: a literal byte is <0> … <255>")),
            }
        } else {
            return Err(format!(
                "`<{inner}>` is neither <Axis1a> … <Axis6a> nor a byte <0> … <255>"
            ));
        }
        rest = &after[close + 1..];
    }
    if rest.contains('>') {
        return Err(format!("`>` without `<` in `{rest}`"));
    }
    literal.extend_from_slice(rest.as_bytes());
    if !literal.is_empty() {
        tokens.push(Token::Literal(literal));
    }
    if !tokens.iter().any(|t| matches!(t, Token::Axis(_))) {
        return Err("the template has no <Axis1a> … <Axis6a>".into());
    }
    Ok(tokens)
}

impl Template {
    /// Largest value 2ᴺ−1.
    pub fn max_count(&self) -> u32 {
        (1u32 << self.bits) - 1
    }

    /// Bytes of one binary value ⌈N/8⌉, or hex digits ⌈N/4⌉.
    fn width(&self) -> usize {
        match self.encoding {
            Encoding::Binary => self.bits.div_ceil(8) as usize,
            Encoding::Hex => self.bits.div_ceil(4) as usize,
            Encoding::Decimal => 0,
        }
    }

    /// Check that the template decodes unambiguously: in decimal, no axis may be followed by
    /// another axis or by a literal starting with a digit; on a `stream` (serial, where
    /// frames follow each other with nothing between them) that holds round the frame too,
    /// the last token followed by the first (a frame ending in an axis ran into the next
    /// frame's first value: `…,410,10,…`).
    pub fn check(&self, stream: bool) -> Result<(), String> {
        if !(8..=24).contains(&self.bits) {
            return Err(format!("bits {} is not 8 … 24", self.bits));
        }
        if self.encoding == Encoding::Decimal {
            let n = self.tokens.len();
            let pairs = if stream { n } else { n.saturating_sub(1) };
            for k in 0..pairs {
                let (a, b) = (&self.tokens[k], &self.tokens[(k + 1) % n]);
                match (a, b) {
                    (Token::Axis(_), Token::Axis(_)) => {
                        return Err(if k + 1 == n {
                            "on a serial line a decimal frame that ends in an axis runs into \
                             the next frame's first value: end it with a separator"
                                .into()
                        } else {
                            "decimal values need a separator between two axes".into()
                        });
                    }
                    (Token::Axis(_), Token::Literal(l)) if l[0].is_ascii_digit() => {
                        return Err(
                            "a decimal value followed by a digit cannot be read back: put a separator after each axis".into(),
                        );
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// The axes (0-based) the template uses, in order of first appearance.
    pub fn axes(&self) -> Vec<usize> {
        let mut out = Vec::new();
        for t in &self.tokens {
            if let Token::Axis(k) = t
                && !out.contains(k)
            {
                out.push(*k);
            }
        }
        out
    }

    /// Write one frame of `counts` (axis K's value at index K) into `out` (cleared first).
    /// Values above 2ᴺ−1 are written as 2ᴺ−1 (the safety layer never produces them).
    pub fn encode(&self, counts: &[u32; 6], out: &mut Vec<u8>) {
        out.clear();
        let max = self.max_count();
        for token in &self.tokens {
            match token {
                Token::Literal(bytes) => out.extend_from_slice(bytes),
                Token::Axis(k) => {
                    let v = counts[*k].min(max);
                    match self.encoding {
                        Encoding::Binary => {
                            let n = self.width();
                            let be = v.to_be_bytes();
                            let bytes = &be[4 - n..];
                            match self.byte_order {
                                ByteOrder::Big => out.extend_from_slice(bytes),
                                ByteOrder::Little => out.extend(bytes.iter().rev()),
                            }
                        }
                        Encoding::Decimal => out.extend_from_slice(v.to_string().as_bytes()),
                        Encoding::Hex => out.extend_from_slice(
                            format!("{v:0width$X}", width = self.width()).as_bytes(),
                        ),
                    }
                }
            }
        }
    }

    /// Read one frame back to the values of the axes it carries (`None` for axes the
    /// template does not use). The frame must match the template exactly.
    pub fn decode(&self, frame: &[u8]) -> Result<[Option<u32>; 6], FrameError> {
        let mut values = [None; 6];
        let mut at = 0usize;
        for token in &self.tokens {
            match token {
                Token::Literal(bytes) => {
                    let end = at + bytes.len();
                    if frame.len() < end {
                        return Err(FrameError::Short(frame.len()));
                    }
                    if &frame[at..end] != bytes.as_slice() {
                        return Err(FrameError::Literal(at));
                    }
                    at = end;
                }
                Token::Axis(k) => {
                    let v = match self.encoding {
                        Encoding::Binary => {
                            let n = self.width();
                            let bytes = frame
                                .get(at..at + n)
                                .ok_or(FrameError::Short(frame.len()))?;
                            let fold = |acc: u32, b: &u8| (acc << 8) | u32::from(*b);
                            let v = match self.byte_order {
                                ByteOrder::Big => bytes.iter().fold(0, fold),
                                ByteOrder::Little => bytes.iter().rev().fold(0, fold),
                            };
                            at += n;
                            v
                        }
                        Encoding::Hex => {
                            let n = self.width();
                            let digits = frame
                                .get(at..at + n)
                                .ok_or(FrameError::Short(frame.len()))?;
                            let text =
                                std::str::from_utf8(digits).map_err(|_| FrameError::Value(at))?;
                            if !text
                                .bytes()
                                .all(|b| b.is_ascii_digit() || (b'A'..=b'F').contains(&b))
                            {
                                return Err(FrameError::Value(at));
                            }
                            let v =
                                u32::from_str_radix(text, 16).map_err(|_| FrameError::Value(at))?;
                            at += n;
                            v
                        }
                        Encoding::Decimal => {
                            let n = frame[at.min(frame.len())..]
                                .iter()
                                .take_while(|b| b.is_ascii_digit())
                                .count();
                            if n == 0 {
                                return Err(if at >= frame.len() {
                                    FrameError::Short(frame.len())
                                } else {
                                    FrameError::Value(at)
                                });
                            }
                            let text = std::str::from_utf8(&frame[at..at + n])
                                .map_err(|_| FrameError::Value(at))?;
                            let v = text.parse::<u32>().map_err(|_| FrameError::Value(at))?;
                            at += n;
                            v
                        }
                    };
                    if v > self.max_count() {
                        return Err(FrameError::Value(at));
                    }
                    values[*k] = Some(v);
                }
            }
        }
        if at != frame.len() {
            return Err(FrameError::Trailing(frame.len() - at));
        }
        Ok(values)
    }

    /// Length of every frame in bytes, where it is fixed (binary and hex); `None` for decimal.
    pub fn fixed_len(&self) -> Option<usize> {
        if self.encoding == Encoding::Decimal {
            return None;
        }
        Some(
            self.tokens
                .iter()
                .map(|t| match t {
                    Token::Literal(b) => b.len(),
                    Token::Axis(_) => self.width(),
                })
                .sum(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn template(text: &str, encoding: Encoding, bits: u32, byte_order: ByteOrder) -> Template {
        let t = Template {
            tokens: parse(text).unwrap(),
            encoding,
            bits,
            byte_order,
        };
        t.check(true).unwrap();
        t
    }

    #[test]
    fn parses_axes_bytes_and_text() {
        let t = parse("<255><255>F1<Axis1a>2<Axis2a>!").unwrap();
        assert_eq!(
            t,
            vec![
                Token::Literal(vec![255, 255, b'F', b'1']),
                Token::Axis(0),
                Token::Literal(vec![b'2']),
                Token::Axis(1),
                Token::Literal(vec![b'!']),
            ]
        );
        for bad in [
            "<Axis7a>",
            "<Axis1b>",
            "<256>",
            "<Axis1a",
            "<Axis1a>>",
            "<Axis01a>",
            "<Axis+1a>",
            "a>b<Axis1a>",
            "text only",
            "<x>",
        ] {
            assert!(parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn every_encoding_round_trips_and_stays_in_range() {
        let counts = [0, 1, 4095, 65535, 0x00ABCD, 1 << 20];
        for (enc, bits) in [
            (Encoding::Binary, 24),
            (Encoding::Binary, 10),
            (Encoding::Decimal, 16),
            (Encoding::Hex, 12),
        ] {
            for order in [ByteOrder::Big, ByteOrder::Little] {
                let t = template(
                    "<255><Axis1a>,<Axis2a>,<Axis3a>,<Axis4a>,<Axis5a>,<Axis6a><10>",
                    enc,
                    bits,
                    order,
                );
                let mut frame = Vec::new();
                t.encode(&counts, &mut frame);
                let back = t.decode(&frame).unwrap();
                for k in 0..6 {
                    assert_eq!(
                        back[k],
                        Some(counts[k].min(t.max_count())),
                        "{enc:?} {bits}"
                    );
                }
                if let Some(n) = t.fixed_len() {
                    assert_eq!(frame.len(), n);
                }
            }
        }
    }

    #[test]
    fn binary_byte_order_is_as_configured() {
        let mut frame = Vec::new();
        template("<Axis1a>", Encoding::Binary, 16, ByteOrder::Big)
            .encode(&[0x1234, 0, 0, 0, 0, 0], &mut frame);
        assert_eq!(frame, [0x12, 0x34]);
        template("<Axis1a>", Encoding::Binary, 16, ByteOrder::Little)
            .encode(&[0x1234, 0, 0, 0, 0, 0], &mut frame);
        assert_eq!(frame, [0x34, 0x12]);
        template("<Axis1a>X", Encoding::Hex, 12, ByteOrder::Big)
            .encode(&[0xAB, 0, 0, 0, 0, 0], &mut frame);
        assert_eq!(frame, b"0ABX");
    }

    #[test]
    fn ambiguous_decimal_templates_are_refused_and_bad_frames_rejected() {
        let t = Template {
            tokens: parse("<Axis1a>0<Axis2a>").unwrap(),
            encoding: Encoding::Decimal,
            bits: 16,
            byte_order: ByteOrder::Big,
        };
        assert!(t.check(false).is_err());
        let t = template("<Axis1a>,<Axis2a>X", Encoding::Decimal, 8, ByteOrder::Big);
        assert_eq!(t.decode(b"12,300X"), Err(FrameError::Value(6)));
        assert_eq!(t.decode(b"12;30X"), Err(FrameError::Literal(2)));
        assert_eq!(t.decode(b"12,30"), Err(FrameError::Short(5)));
        assert_eq!(t.decode(b"12,30XX"), Err(FrameError::Trailing(1)));
    }
}
