//! The brake pipe by finite elements (thesis eq. 1-11).
use super::Kind;
pub static KINDS: &[Kind] = &[];
