//! The serde form of the twin's complex numbers: `{"re": …, "im": …}`.
//!
//! The twin's phasors are num-complex's `Complex64`; serialised as num-complex does it they
//! would be `[re, im]` pairs. [`CircuitPoint`](crate::CircuitPoint) keeps its fields under
//! `re` and `im`, as the files and JSON written before hold them.

use num_complex::Complex64;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

#[derive(Serialize, Deserialize)]
struct ReIm {
    re: f64,
    im: f64,
}

pub(crate) fn serialize<S: Serializer>(z: &Complex64, s: S) -> Result<S::Ok, S::Error> {
    ReIm { re: z.re, im: z.im }.serialize(s)
}

pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Complex64, D::Error> {
    let ReIm { re, im } = ReIm::deserialize(d)?;
    Ok(Complex64::new(re, im))
}

#[cfg(test)]
mod tests {
    use crate::{operating_point, CircuitPoint, Load, MotorParams};

    /// A circuit point's phasors are written as `{"re", "im"}` objects and read back exactly.
    #[test]
    fn circuit_points_keep_re_im_fields() {
        let motor = MotorParams::paper_500w().check().expect("preset");
        let op = operating_point(&motor, 80.0, 50.0, &Load::default()).expect("solves");
        let json = serde_json::to_string(&op).expect("serialise");
        let re_im = |z: num_complex::Complex64| {
            format!(
                "{{\"re\":{},\"im\":{}}}",
                serde_json::json!(z.re),
                serde_json::json!(z.im)
            )
        };
        assert!(json.contains(&format!("\"stator_current\":{}", re_im(op.stator_current))));
        assert!(json.contains(&format!("\"rotor_current\":{}", re_im(op.rotor_current))));
        let back: CircuitPoint = serde_json::from_str(&json).expect("deserialise");
        assert_eq!(back, op);
    }
}
