//! The unit tests' generator: the shared one of `setloc-testkit`, under the name they use.

pub(crate) use setloc_testkit::xorshift;
