//! `operators!`: turns the table of operators (`ops.rs`) into everything that dispatches on an
//! operator, so that no list of operators is written by hand anywhere else.
//!
//! From one invocation it generates, in the module that invokes it:
//!
//! * the expression language: [`UnaryOp`](crate::UnaryOp), [`BinaryOp`](crate::BinaryOp), the
//!   [`Expr`](crate::Expr) builder methods (`method:`) and operator overloads (`operator:`);
//! * the lowered code `Code` (one variant per operator, then the steps the lowering and the
//!   peephole make: `Same`, `AddSqr`, `SqrAddSqr`) and `code(op, same_operands)`;
//! * the hot steps `forward_step` and `backward_step`: one flat `match` on `Code`, each arm the
//!   table's expression inlined with the rounding back-end `R` (monomorphic, one jump table);
//! * the portable `eval` and `rev` (constant folding, steps on one slot, tests);
//! * the derivatives: `UnaryOp::factor`, `deriv1`, `deriv2`, the binary gradient dispatch
//!   `binary_grad_runs`, and the facts the gradient plan reads (`chain_is_product`,
//!   `is_product`, `constant_derivative`, `partner`, `commutative`);
//! * for tests, every operator (`UnaryOp::samples`, `BinaryOp::all`).
//!
//! The table's closures (`|r, a| r.sqr(a)`) are not closures at run time: each parameter is
//! bound by a `let` to the value at the place of use and the body is pasted there.

/// See the module doc; the grammar is the one of the table in `ops.rs`.
macro_rules! operators {
    (
        unary {
            $(
                $(#[$udoc:meta])*
                $uname:ident $( ($up:ident : $upty:ty) samples [$($usample:expr),+] )? {
                    $( method: $umethod:ident, )?
                    $( operator: $utrait:ident :: $utmeth:ident, )?
                    forward: |$ufr:pat_param, $ufa:pat_param| $ufwd:expr,
                    reverse: |$urr:pat_param, $urz:pat_param, $ura:pat_param| $urev:expr,
                    derivative: |$uda:pat_param, $udz:pat_param, $udp:pat_param| $ufactor:expr,
                    $( chain: |$ucf:pat_param, $ucda:pat_param| $uchain:expr, )?
                    $( partner: $upartner:ident, )?
                    $( constant_derivative: $ucd:literal, )?
                }
            )*
        }
        binary {
            $(
                $(#[$bdoc:meta])*
                $bname:ident {
                    $( method: $bmethod:ident, )?
                    $( operator: $btrait:ident :: $btmeth:ident, )?
                    $( commutative: $bcomm:literal, )?
                    forward: |$bfr:pat_param, $bfa:pat_param, $bfb:pat_param| $bfwd:expr,
                    reverse: |$brr:pat_param, $brz:pat_param, $bra:pat_param, $brb:pat_param| $brev:expr,
                    derivative: |$bdz:pat_param, $bda:pat_param, $bdb:pat_param, $bdda:pat_param, $bddb:pat_param| $bderiv:expr,
                    $( product: $bprod:literal, )?
                    $( constant_derivative: $bcd:literal, )?
                }
            )*
        }
    ) => {
        /// Unary operations of the expression language (the table in `tape/ops.rs`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum UnaryOp {
            $( $(#[$udoc])* $uname $(($upty))?, )*
        }

        /// Binary operations of the expression language (the table in `tape/ops.rs`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum BinaryOp {
            $( $(#[$bdoc])* $bname, )*
        }

        $( operators!(@unary_method $uname [$($umethod)?] [$($up : $upty)?] $(#[$udoc])*); )*
        $( operators!(@unary_operator $uname [$($utrait :: $utmeth)?]); )*
        $( operators!(@binary_method $bname [$($bmethod)?] $(#[$bdoc])*); )*
        $( operators!(@binary_operator $bname [$($btrait :: $btmeth)?]); )*

        /// An operation of the tape, flattened so that dispatch is one jump table: the
        /// operators of the table, then the steps that lowering and the peephole make.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub(super) enum Code {
            $( $uname $(($upty))?, )*
            $( $bname, )*
            /// A binary operation whose operands are one slot (`x · x`): both narrowings apply
            /// to it.
            Same(BinaryOp),
            /// `a + b²`, two instructions in one step: the square, of slot `b`, is used by this
            /// sum only, and is kept in slot `aux` (see `peephole`).
            AddSqr,
            /// `a² + b²`, three instructions in one step, the squares kept in `aux2` and `aux`.
            SqrAddSqr,
        }

        /// The code of an instruction `op` (`same_operands`: both operands are one slot).
        #[allow(unused_variables)]
        pub(super) fn code(op: Op, same_operands: bool) -> Code {
            match op {
                $( Op::Unary(UnaryOp::$uname $(($up))?) => Code::$uname $(($up))?, )*
                Op::Binary(o) if same_operands => Code::Same(o),
                $( Op::Binary(BinaryOp::$bname) => Code::$bname, )*
            }
        }

        /// Forward value of one operation, rounded portably (as [`Interval`]'s methods).
        #[inline(always)]
        #[allow(unused_variables)]
        pub(crate) fn eval(op: Op, a: Interval, b: Interval) -> Interval {
            let r = setloc_interval::internal::Portable;
            match op {
                $( Op::Unary(UnaryOp::$uname $(($up))?) => {
                    let $ufr = r;
                    let $ufa = a;
                    $ufwd
                } )*
                $( Op::Binary(BinaryOp::$bname) => {
                    let $bfr = r;
                    let $bfa = a;
                    let $bfb = b;
                    $bfwd
                } )*
            }
        }

        /// Backward step of one operation, rounded portably: contracted operands given the
        /// result `z` (a unary operation's narrowing twice).
        #[inline(always)]
        #[allow(unused_variables)]
        pub(super) fn rev(op: Op, z: Interval, a: Interval, b: Interval) -> (Interval, Interval) {
            let r = setloc_interval::internal::Portable;
            match op {
                $( Op::Unary(UnaryOp::$uname $(($up))?) => {
                    let a2 = {
                        let $urr = r;
                        let $urz = z;
                        let $ura = a;
                        $urev
                    };
                    (a2, a2)
                } )*
                $( Op::Binary(BinaryOp::$bname) => {
                    let $brr = r;
                    let $brz = z;
                    let $bra = a;
                    let $brb = b;
                    $brev
                } )*
            }
        }

        /// One step of the forward pass on its first operand `a` (the other operands are read
        /// from `vals`): the result, and for `Code::AddSqr` and `Code::SqrAddSqr` the squares
        /// stored in `aux2` and `aux` (entire otherwise), for a backward step that follows at
        /// once.
        #[inline(always)]
        #[allow(unused_variables)]
        pub(super) fn forward_step<R: setloc_interval::internal::Rounding>(
            r: R,
            vals: &mut $crate::tape::workspace::Ws<'_>,
            s: &$crate::tape::lower::Step,
            a: Interval,
        ) -> (Interval, (Interval, Interval)) {
            use $crate::tape::peephole as fused;
            // The second operand is loaded by the binary arms only.
            let b = || vals.get(s.b);
            let mut t = (Interval::ENTIRE, Interval::ENTIRE);
            let f = match s.code {
                $( Code::$uname $(($up))? => {
                    let $ufr = r;
                    let $ufa = a;
                    $ufwd
                } )*
                $( Code::$bname => {
                    let $bfr = r;
                    let $bfa = a;
                    let $bfb = b();
                    $bfwd
                } )*
                Code::Same(o) => eval(Op::Binary(o), a, a),
                Code::AddSqr => {
                    let bv = b();
                    fused::add_sqr_forward(r, vals, s, a, bv, &mut t)
                }
                Code::SqrAddSqr => fused::sqr_add_sqr_forward(r, vals, s, a, &mut t),
            };
            (f, t)
        }

        /// One step of the backward pass, on the step's narrowed result `z` and first operand
        /// `a`; `aux` reads the values of slots `aux2` and `aux` (a fused step's squares),
        /// called by those steps only. Stores the narrowed operands and marks those that
        /// changed.
        #[inline(always)]
        #[allow(unused_variables)]
        pub(super) fn backward_step<R: setloc_interval::internal::Rounding>(
            r: R,
            vals: &mut $crate::tape::workspace::Ws<'_>,
            dirty: &mut $crate::tape::workspace::Flags<'_>,
            s: &$crate::tape::lower::Step,
            z: Interval,
            a: Interval,
            aux: impl FnOnce(&$crate::tape::workspace::Ws<'_>) -> (Interval, Interval),
        ) {
            use $crate::tape::hc4::{store, store2};
            use $crate::tape::peephole as fused;
            let b = || vals.get(s.b);
            let (wa, wb) = (s.wa, s.wb);
            // Each arm stores its results itself (no tuple merged after the match: that went
            // through memory and stalled store forwarding).
            match s.code {
                $( Code::$uname $(($up))? => {
                    let a2 = {
                        let $urr = r;
                        let $urz = z;
                        let $ura = a;
                        $urev
                    };
                    store(vals, dirty, wa, a2, a)
                } )*
                $( Code::$bname => {
                    let bv = b();
                    let ab2 = {
                        let $brr = r;
                        let $brz = z;
                        let $bra = a;
                        let $brb = bv;
                        $brev
                    };
                    store2(vals, dirty, s, ab2, (a, bv));
                } )*
                Code::Same(o) => {
                    let (a2, b2) = rev(Op::Binary(o), z, a, a);
                    store(vals, dirty, wa, a2 & b2, a);
                }
                Code::AddSqr => {
                    let (bv, t) = (b(), aux(vals).1);
                    fused::add_sqr_backward(r, vals, dirty, s, z, a, bv, t);
                }
                Code::SqrAddSqr => {
                    let (bv, (ta, tb)) = (b(), aux(vals));
                    fused::sqr_add_sqr_backward(r, vals, dirty, s, z, a, bv, (ta, tb));
                }
            }
        }

        impl UnaryOp {
            /// `f'(a)` for `z = f(a)` (`partner`: the value of [`UnaryOp::partner`] of `a`, if
            /// the tape computes it).
            #[inline(always)]
            #[allow(unused_variables)]
            pub(super) fn factor(self, a: Interval, z: Interval, partner: Option<Interval>) -> Interval {
                match self {
                    $( UnaryOp::$uname $(($up))? => {
                        let $uda = a;
                        let $udz = z;
                        let $udp = partner;
                        $ufactor
                    } )*
                }
            }

            /// Whether the derivative is `factor · da` (then a unit `da = ±1` gives the factor
            /// up to its sign, see the gradient plan's unit runs).
            pub(super) fn chain_is_product(self) -> bool {
                match self {
                    $( UnaryOp::$uname $((operators!(@ignore $up)))? => operators!(@is_default_chain $(|$ucf, $ucda| $uchain)?), )*
                }
            }

            /// Whether the derivative does not depend on the operand's value (only on its
            /// derivative): then constant operand derivatives give a constant one.
            pub(super) fn constant_derivative(self) -> bool {
                match self {
                    $( UnaryOp::$uname $((operators!(@ignore $up)))? => operators!(@or_false $($ucd)?), )*
                }
            }

            /// The operation whose value on the same operand gives this one's derivative
            /// (`cos a` for `sin a`), if the table names one.
            pub(super) fn partner(self) -> Option<UnaryOp> {
                match self {
                    $( UnaryOp::$uname $((operators!(@ignore $up)))? => operators!(@partner $($upartner)?), )*
                }
            }

            /// Every operation, with the table's sample payloads.
            #[cfg(test)]
            #[allow(clippy::vec_init_then_push)] // one push per entry, however many samples
            pub(crate) fn samples() -> Vec<UnaryOp> {
                let mut all = Vec::new();
                $( operators!(@sample all $uname $([$($usample),+])?); )*
                all
            }
        }

        impl BinaryOp {
            /// Whether `op(a, b) = op(b, a)` (the compiler orders the operands once).
            pub(super) fn commutative(self) -> bool {
                match self {
                    $( BinaryOp::$bname => operators!(@or_false $($bcomm)?), )*
                }
            }

            /// Whether the operation is the product (`∂/∂a = b`, `∂/∂b = a`: unit operand
            /// derivatives give an operand up to its sign, see the gradient plan's unit runs).
            pub(super) fn is_product(self) -> bool {
                match self {
                    $( BinaryOp::$bname => operators!(@or_false $($bprod)?), )*
                }
            }

            /// Whether the derivative does not depend on the operands' values.
            pub(super) fn constant_derivative(self) -> bool {
                match self {
                    $( BinaryOp::$bname => operators!(@or_false $($bcd)?), )*
                }
            }

            /// Every operation.
            #[cfg(test)]
            pub(crate) fn all() -> Vec<BinaryOp> {
                vec![$( BinaryOp::$bname ),*]
            }
        }

        /// Derivative of a unary operation from its factor ([`UnaryOp::factor`]) and the
        /// operand's.
        #[inline(always)]
        #[allow(unused_variables)]
        pub(super) fn deriv1(u: UnaryOp, factor: Interval, da: Interval) -> Interval {
            if da == Interval::ZERO {
                return Interval::ZERO;
            }
            match u {
                $( UnaryOp::$uname $((operators!(@ignore $up)))? => {
                    operators!(@chain factor, da; $(|$ucf, $ucda| $uchain)?)
                } )*
            }
        }

        /// Derivative of a binary operation (chain rule) as an enclosure over the box; `None`
        /// is a structurally zero operand derivative (at least one is present).
        #[inline(always)]
        #[allow(unused_variables)]
        pub(super) fn deriv2(
            o: BinaryOp,
            z: Interval,
            a: Interval,
            b: Interval,
            da: Option<Interval>,
            db: Option<Interval>,
        ) -> Interval {
            match o {
                $( BinaryOp::$bname => {
                    let $bdz = z;
                    let $bda = a;
                    let $bdb = b;
                    let $bdda = da;
                    let $bddb = db;
                    $bderiv
                } )*
            }
        }

        /// The gradient entries of one binary instruction, one arm per operation so that each
        /// loop is specialised to it.
        #[inline(always)]
        pub(super) fn binary_grad_runs(
            o: BinaryOp,
            z: Interval,
            a: Interval,
            b: Interval,
            runs: [&[[u32; 3]]; 5],
            grads: &mut [Interval],
        ) {
            match o {
                $( BinaryOp::$bname => {
                    $crate::tape::gradient::binary_runs(BinaryOp::$bname, z, a, b, runs, grads)
                } )*
            }
        }
    };

    (@unary_method $name:ident [] $($rest:tt)*) => {};
    (@unary_method $name:ident [$method:ident] [$($p:ident : $pty:ty)?] $(#[$doc:meta])*) => {
        impl $crate::Expr {
            $(#[$doc])*
            pub fn $method(&self $(, $p: $pty)?) -> $crate::Expr {
                self.unary(UnaryOp::$name $(($p))?)
            }
        }
    };
    (@unary_operator $name:ident []) => {};
    (@unary_operator $name:ident [$tr:ident :: $m:ident]) => {
        impl std::ops::$tr for $crate::Expr {
            type Output = $crate::Expr;
            fn $m(self) -> $crate::Expr {
                self.unary(UnaryOp::$name)
            }
        }
        impl std::ops::$tr for &$crate::Expr {
            type Output = $crate::Expr;
            fn $m(self) -> $crate::Expr {
                self.unary(UnaryOp::$name)
            }
        }
    };
    (@binary_method $name:ident [] $($rest:tt)*) => {};
    (@binary_method $name:ident [$method:ident] $(#[$doc:meta])*) => {
        impl $crate::Expr {
            $(#[$doc])*
            pub fn $method(&self, b: &$crate::Expr) -> $crate::Expr {
                self.binary(BinaryOp::$name, b)
            }
        }
    };
    (@binary_operator $name:ident []) => {};
    (@binary_operator $name:ident [$tr:ident :: $m:ident]) => {
        impl<R: Into<$crate::Expr>> std::ops::$tr<R> for $crate::Expr {
            type Output = $crate::Expr;
            fn $m(self, rhs: R) -> $crate::Expr {
                self.binary(BinaryOp::$name, &rhs.into())
            }
        }
        impl<R: Into<$crate::Expr>> std::ops::$tr<R> for &$crate::Expr {
            type Output = $crate::Expr;
            fn $m(self, rhs: R) -> $crate::Expr {
                self.binary(BinaryOp::$name, &rhs.into())
            }
        }
        impl std::ops::$tr<$crate::Expr> for f64 {
            type Output = $crate::Expr;
            fn $m(self, rhs: $crate::Expr) -> $crate::Expr {
                $crate::Expr::constant(self).binary(BinaryOp::$name, &rhs)
            }
        }
        impl std::ops::$tr<&$crate::Expr> for f64 {
            type Output = $crate::Expr;
            fn $m(self, rhs: &$crate::Expr) -> $crate::Expr {
                $crate::Expr::constant(self).binary(BinaryOp::$name, rhs)
            }
        }
        impl std::ops::$tr<$crate::Expr> for Interval {
            type Output = $crate::Expr;
            fn $m(self, rhs: $crate::Expr) -> $crate::Expr {
                $crate::Expr::constant(self).binary(BinaryOp::$name, &rhs)
            }
        }
        impl std::ops::$tr<&$crate::Expr> for Interval {
            type Output = $crate::Expr;
            fn $m(self, rhs: &$crate::Expr) -> $crate::Expr {
                $crate::Expr::constant(self).binary(BinaryOp::$name, rhs)
            }
        }
    };
    (@ignore $p:ident) => { _ };
    (@or_false) => { false };
    (@or_false $v:literal) => { $v };
    (@partner) => { None };
    (@partner $p:ident) => { Some(UnaryOp::$p) };
    (@is_default_chain) => { true };
    (@is_default_chain $($custom:tt)+) => { false };
    (@chain $f:ident, $da:ident;) => { $f * $da };
    (@chain $f:ident, $da:ident; |$cf:pat_param, $cda:pat_param| $e:expr) => {{
        let $cf = $f;
        let $cda = $da;
        $e
    }};
    (@sample $all:ident $name:ident) => { $all.push(UnaryOp::$name) };
    (@sample $all:ident $name:ident [$($s:expr),+]) => { $( $all.push(UnaryOp::$name($s)); )+ };
}

pub(super) use operators;
