//! ECP brake components (AAR S-4200; thesis sections 2.3 and 3).
use super::Kind;
pub static KINDS: &[Kind] = &[];
