//! The unit tests' generators: the shared ones of `setloc-testkit`, under the name they use.

pub(crate) use setloc_testkit::{uniform, xorshift};
