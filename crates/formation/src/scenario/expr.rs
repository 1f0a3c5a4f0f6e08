//! Small arithmetic expressions of the time `t`: `+ - * / ^`, unary signs,
//! parentheses, `pi`, `e`, `t` and a fixed set of functions. Parsed once,
//! constant-folded, then evaluated allocation-free.

use crate::model::trig::sin_cos;
use std::f64::consts::{E, PI};
use std::fmt;

/// Maximum nesting of parentheses, function calls, unary signs and exponents.
const MAX_NESTING: usize = 64;
/// Maximum number of tokens; bounds the depth of the tree (and of evaluation).
const MAX_TOKENS: usize = 1000;
const T_NOT_ALLOWED: &str = "`t` is only allowed in the reference's `v` and `omega`";

type F1 = fn(f64) -> f64;
type F2 = fn(f64, f64) -> f64;

/// The functions of one argument.
const FN1: [(&str, F1); 16] = [
    ("sin", sin),
    ("cos", cos),
    ("tan", f64::tan),
    ("asin", f64::asin),
    ("acos", f64::acos),
    ("atan", f64::atan),
    ("sinh", f64::sinh),
    ("cosh", f64::cosh),
    ("tanh", f64::tanh),
    ("exp", f64::exp),
    ("ln", f64::ln),
    ("log10", f64::log10),
    ("sqrt", f64::sqrt),
    ("abs", f64::abs),
    ("floor", f64::floor),
    ("ceil", f64::ceil),
];

/// `sin x` by the crate's kernel (`model::trig`), as every heading's.
fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// `cos x` by the crate's kernel (`model::trig`), as every heading's.
fn cos(x: f64) -> f64 {
    sin_cos(x).1
}

/// The functions of two arguments.
const FN2: [(&str, F2); 3] = [("atan2", f64::atan2), ("min", f64::min), ("max", f64::max)];

/// The tree; every operator is a function of one or two arguments.
#[derive(Debug, Clone)]
enum Node {
    Num(f64),
    T,
    Call1(F1, Box<Node>),
    Call2(F2, Box<Node>, Box<Node>),
}

impl Node {
    fn eval(&self, t: f64) -> f64 {
        match self {
            Node::Num(v) => *v,
            Node::T => t,
            Node::Call1(f, a) => f(a.eval(t)),
            Node::Call2(f, a, b) => f(a.eval(t), b.eval(t)),
        }
    }

    /// Replaces a node whose children are all literals by its value, computed
    /// with [`Node::eval`] itself, so folding never changes a bit. Applied to
    /// every node as it is built, this folds every `t`-free subtree.
    fn fold(self) -> Node {
        let num = |n: &Node| matches!(n, Node::Num(_));
        let constant = match &self {
            Node::Call1(_, a) => num(a),
            Node::Call2(_, a, b) => num(a) && num(b),
            Node::Num(_) | Node::T => false,
        };
        if !constant {
            return self;
        }
        Node::Num(self.eval(0.0))
    }
}

/// A parsed expression of the time `t`, constant-folded.
#[derive(Debug, Clone)]
pub struct Expr {
    root: Node,
}

impl Expr {
    /// Parses `source`; `t` is accepted only when `allow_t`.
    pub fn parse(source: &str, allow_t: bool) -> Result<Expr, ExprError> {
        let chars: Vec<char> = source.chars().collect();
        let tokens = tokenize(&chars)?;
        if tokens.is_empty() {
            return fail(0, "empty expression");
        }
        let mut parser = Parser {
            chars,
            tokens,
            next: 0,
            depth: 0,
            allow_t,
        };
        let root = parser.expr()?;
        if parser.next < parser.tokens.len() {
            return parser.unexpected();
        }
        Ok(Expr { root })
    }

    /// The constant expression `x`.
    pub fn number(x: f64) -> Expr {
        Expr { root: Node::Num(x) }
    }

    /// Evaluates at time `t` (ignored by a constant expression). Allocation-free, no panics.
    pub fn eval(&self, t: f64) -> f64 {
        self.root.eval(t)
    }

    /// `Some(value)` when the expression does not depend on `t`.
    pub fn constant(&self) -> Option<f64> {
        match self.root {
            Node::Num(v) => Some(v),
            _ => None,
        }
    }
}

/// Why an expression was rejected, and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExprError {
    /// 0-based character (not byte) offset in the source where the problem is.
    pub position: usize,
    /// A human-readable reason, e.g. "expected `)`" or "unknown symbol `foo` (known: ...)".
    pub message: String,
}

impl fmt::Display for ExprError {
    /// Formats as `"<message> at character <position + 1>"`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at character {}", self.message, self.position + 1)
    }
}

impl std::error::Error for ExprError {}

fn fail<T>(position: usize, message: impl Into<String>) -> Result<T, ExprError> {
    let message = message.into();
    Err(ExprError { position, message })
}

#[derive(Debug, Clone, Copy)]
enum Tok {
    Num(f64),
    Name,
    Sym(char),
}

/// A token and the character range `start..end` of its text.
#[derive(Debug, Clone, Copy)]
struct Token {
    tok: Tok,
    start: usize,
    end: usize,
}

fn skip_digits(chars: &[char], mut i: usize) -> usize {
    while chars.get(i).is_some_and(char::is_ascii_digit) {
        i += 1;
    }
    i
}

fn tokenize(chars: &[char]) -> Result<Vec<Token>, ExprError> {
    let mut tokens = Vec::new();
    let mut i = 0;
    while let Some(&c) = chars.get(i) {
        let start = i;
        let tok = if c.is_ascii_whitespace() {
            i += 1;
            continue;
        } else if c.is_ascii_digit() || c == '.' {
            i = skip_digits(chars, i);
            if chars.get(i) == Some(&'.') {
                i = skip_digits(chars, i + 1);
            }
            if matches!(chars.get(i), Some('e' | 'E')) {
                let sign = matches!(chars.get(i + 1), Some('+' | '-'));
                i = skip_digits(chars, i + 1 + usize::from(sign));
            }
            let lexeme: String = chars[start..i].iter().collect();
            match lexeme.parse() {
                Ok(v) => Tok::Num(v),
                Err(_) => return fail(start, format!("malformed number `{lexeme}`")),
            }
        } else if c.is_ascii_alphabetic() || c == '_' {
            let word = |c: &char| c.is_ascii_alphanumeric() || *c == '_';
            while chars.get(i).is_some_and(word) {
                i += 1;
            }
            Tok::Name
        } else if "+-*/^(),".contains(c) {
            i += 1;
            Tok::Sym(c)
        } else {
            return fail(i, format!("unexpected character `{}`", c.escape_debug()));
        };
        if tokens.len() == MAX_TOKENS {
            return fail(start, format!("expression longer than {MAX_TOKENS} tokens"));
        }
        tokens.push(Token { tok, start, end: i });
    }
    Ok(tokens)
}

fn lookup<F: Copy>(table: &[(&str, F)], name: &str) -> Option<F> {
    table.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
}

type Parsed = Result<Node, ExprError>;

struct Parser {
    chars: Vec<char>,
    tokens: Vec<Token>,
    next: usize,
    depth: usize,
    allow_t: bool,
}

impl Parser {
    fn position(&self) -> usize {
        self.tokens
            .get(self.next)
            .map_or(self.chars.len(), |t| t.start)
    }

    fn peek_sym(&self) -> Option<char> {
        match self.tokens.get(self.next)?.tok {
            Tok::Sym(c) => Some(c),
            _ => None,
        }
    }

    /// Consumes the next token if it is the symbol `c`.
    fn eat(&mut self, c: char) -> bool {
        let hit = self.peek_sym() == Some(c);
        self.next += usize::from(hit);
        hit
    }

    fn text(&self, token: Token) -> String {
        self.chars[token.start..token.end].iter().collect()
    }

    fn unexpected<T>(&self) -> Result<T, ExprError> {
        match self.tokens.get(self.next) {
            Some(&token) => fail(token.start, format!("unexpected `{}`", self.text(token))),
            None => fail(self.chars.len(), "unexpected end of expression"),
        }
    }

    /// Runs `inner` one nesting level deeper, failing beyond [`MAX_NESTING`].
    fn nested<R>(
        &mut self,
        position: usize,
        inner: impl FnOnce(&mut Self) -> Result<R, ExprError>,
    ) -> Result<R, ExprError> {
        if self.depth == MAX_NESTING {
            return fail(
                position,
                format!("nesting deeper than {MAX_NESTING} levels"),
            );
        }
        self.depth += 1;
        let result = inner(self);
        self.depth -= 1;
        result
    }

    /// A left-associative chain of `operand`s joined by the operators in `ops`.
    fn chain(&mut self, ops: [(char, F2); 2], operand: fn(&mut Self) -> Parsed) -> Parsed {
        let mut lhs = operand(self)?;
        while let Some(&(_, op)) = ops.iter().find(|(c, _)| self.peek_sym() == Some(*c)) {
            self.next += 1;
            let rhs = operand(self)?;
            lhs = Node::Call2(op, Box::new(lhs), Box::new(rhs)).fold();
        }
        Ok(lhs)
    }

    fn expr(&mut self) -> Parsed {
        self.chain([('+', |a, b| a + b), ('-', |a, b| a - b)], Self::term)
    }

    fn term(&mut self) -> Parsed {
        self.chain([('*', |a, b| a * b), ('/', |a, b| a / b)], Self::unary)
    }

    fn unary(&mut self) -> Parsed {
        let position = self.position();
        if self.eat('+') {
            return self.nested(position, Self::unary);
        }
        if !self.eat('-') {
            return self.power();
        }
        let operand = self.nested(position, Self::unary)?;
        Ok(Node::Call1(|a| -a, Box::new(operand)).fold())
    }

    fn power(&mut self) -> Parsed {
        let base = self.primary()?;
        let position = self.position();
        if !self.eat('^') {
            return Ok(base);
        }
        let exponent = self.nested(position, Self::unary)?;
        Ok(Node::Call2(f64::powf, Box::new(base), Box::new(exponent)).fold())
    }

    fn primary(&mut self) -> Parsed {
        let Some(&token) = self.tokens.get(self.next) else {
            return self.unexpected();
        };
        match token.tok {
            Tok::Num(v) => {
                self.next += 1;
                Ok(Node::Num(v))
            }
            Tok::Sym('(') => {
                self.next += 1;
                let inner = self.nested(token.start, Self::expr)?;
                if !self.eat(')') {
                    return fail(self.position(), "expected `)`");
                }
                Ok(inner)
            }
            Tok::Name => {
                self.next += 1;
                self.name(&self.text(token), token.start)
            }
            Tok::Sym(_) => self.unexpected(),
        }
    }

    fn name(&mut self, name: &str, position: usize) -> Parsed {
        match name {
            "pi" => return Ok(Node::Num(PI)),
            "e" => return Ok(Node::Num(E)),
            "t" if self.allow_t => return Ok(Node::T),
            "t" => return fail(position, T_NOT_ALLOWED),
            _ => {}
        }
        if let Some(f) = lookup(&FN1, name) {
            let [a] = self.arguments(name, position)?;
            return Ok(Node::Call1(f, Box::new(a)).fold());
        }
        if let Some(f) = lookup(&FN2, name) {
            let [a, b] = self.arguments(name, position)?;
            return Ok(Node::Call2(f, Box::new(a), Box::new(b)).fold());
        }
        let t = if self.allow_t { "t, " } else { "" };
        let functions = FN1.iter().map(|f| f.0).chain(FN2.iter().map(|f| f.0));
        let functions = functions.collect::<Vec<_>>().join(", ");
        let message = format!("unknown symbol `{name}` (known: pi, e, {t}{functions})");
        fail(position, message)
    }

    /// The parenthesised, comma-separated arguments of the function `name`,
    /// which must number exactly `N`.
    fn arguments<const N: usize>(&mut self, name: &str, at: usize) -> Result<[Node; N], ExprError> {
        let open = self.position();
        if !self.eat('(') {
            return fail(open, format!("expected `(` after `{name}`"));
        }
        let args = self.nested(open, |p| {
            let mut args = Vec::new();
            if p.eat(')') {
                return Ok(args);
            }
            loop {
                args.push(p.expr()?);
                if p.eat(')') {
                    return Ok(args);
                }
                if !p.eat(',') {
                    return fail(p.position(), "expected `,` or `)`");
                }
            }
        })?;
        let plural = if N == 1 { "" } else { "s" };
        args.try_into().or_else(|args: Vec<Node>| {
            let found = args.len();
            fail(
                at,
                format!("`{name}` takes {N} argument{plural}, found {found}"),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn val(source: &str) -> f64 {
        Expr::parse(source, false).unwrap().constant().unwrap()
    }

    fn at(source: &str, t: f64) -> f64 {
        Expr::parse(source, true).unwrap().eval(t)
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(val("-2^2"), -4.0);
        assert_eq!(val("2^3^2"), 512.0);
        assert_eq!(val("2^-1"), 0.5);
        assert_eq!(val("2^-2^2"), 0.0625);
        assert_eq!(val("(-2)^2"), 4.0);
        assert_eq!(val("1 - 2 - 3"), -4.0);
        assert_eq!(val("8/4/2"), 1.0);
        assert_eq!(val("2+3*4"), 14.0);
        assert_eq!(val("--2"), 2.0);
        assert_eq!(val("+2 - -3"), 5.0);
        assert_eq!(val(" \t(1 +\n2) * 3 "), 9.0);
        assert_eq!(at("-t", 3.0), -3.0);
    }

    #[test]
    fn literals() {
        assert_eq!(val("0.5"), 0.5);
        assert_eq!(val("1e-3"), 0.001);
        assert_eq!(val("2.5E+4"), 25000.0);
        assert_eq!(val(".5"), 0.5);
        assert_eq!(val("3."), 3.0);
        assert_eq!(val("0.1").to_bits(), 0.1f64.to_bits());
    }

    #[test]
    fn constants_and_functions() {
        assert_eq!(val("pi/3"), PI / 3.0);
        assert_eq!(val("e"), E);
        assert_eq!(val("atan2(1, -1)"), 3.0 * PI / 4.0);
        assert_eq!(val("min(2, -3)"), -3.0);
        assert_eq!(val("max(2, -3)"), 2.0);
        assert_eq!(val("log10(1000)"), 3.0);
        assert_eq!(val("ln(e)"), 1.0);
        assert_eq!(val("floor(-1.5)"), -2.0);
        assert_eq!(val("ceil(-1.5)"), -1.0);
        assert_eq!(val("abs(-2.5)"), 2.5);
        assert_eq!(val("sqrt(16)"), 4.0);
        assert!(val("ln(-1)").is_nan());
        assert_eq!(val("1/0"), f64::INFINITY);
        assert_eq!(val("sin(pi/2) + cos(0) + exp(0) + tanh(0)"), 3.0);
    }

    /// The evaluator does the arithmetic of the expression as written, bit for
    /// bit; its `cos` is the kernel's, within 2 ulp of the C library's.
    #[test]
    fn reference_expressions_match_rust_bit_for_bit() {
        let v = at("3.25 - 0.25*cos(0.24*t)", 2.0);
        assert_eq!(v.to_bits(), (3.25 - 0.25 * cos(0.24f64 * 2.0)).to_bits());
        let w = at("0.1*cos(0.2*t)", 2.0);
        assert_eq!(w.to_bits(), (0.1 * cos(0.2f64 * 2.0)).to_bits());
        for x in [0.48, 0.4, -7.5, 123.25] {
            let (got, libm) = (cos(x), f64::cos(x));
            assert!((got - libm).abs() <= 2.0 * f64::EPSILON * libm.abs(), "{x}");
            let (got, libm) = (sin(x), f64::sin(x));
            assert!((got - libm).abs() <= 2.0 * f64::EPSILON * libm.abs(), "{x}");
        }
    }

    #[test]
    fn constant_folding() {
        assert_eq!(val("pi/4"), PI / 4.0);
        assert_eq!(Expr::parse("t + 1", true).unwrap().constant(), None);
        let expr = Expr::parse("2*pi*t", true).unwrap();
        let Node::Call2(_, a, b) = &expr.root else {
            panic!("{expr:?}")
        };
        assert!(matches!((&**a, &**b), (Node::Num(v), Node::T) if *v == 2.0 * PI));
        for t in [0.0, 0.1, 1.0, -3.7, 12345.678, 1e-9] {
            assert_eq!(expr.eval(t).to_bits(), (2.0 * PI * t).to_bits());
        }
    }

    #[test]
    fn errors_name_position_and_offender() {
        let cases = [
            ("", 0, "empty expression"),
            (" \t\n ", 0, "empty expression"),
            ("-", 1, "unexpected end of expression"),
            ("2+", 2, "unexpected end of expression"),
            ("(", 1, "unexpected end of expression"),
            ("(2", 2, "expected `)`"),
            ("()", 1, "unexpected `)`"),
            ("2 ** 3", 3, "unexpected `*`"),
            ("2 3", 2, "unexpected `3`"),
            ("sin()", 0, "`sin` takes 1 argument, found 0"),
            ("sin(1, 2)", 0, "`sin` takes 1 argument, found 2"),
            ("atan2(1)", 0, "`atan2` takes 2 arguments, found 1"),
            ("min(1 2)", 6, "expected `,` or `)`"),
            ("sin 2", 4, "expected `(` after `sin`"),
            ("1e", 0, "malformed number `1e`"),
            ("1 + 1e+", 4, "malformed number `1e+`"),
            ("..5", 0, "malformed number `.`"),
            ("2 * é", 4, "unexpected character `é`"),
            ("2*foo", 2, "unknown symbol `foo` (known: pi, e, t, sin,"),
            ("PI", 0, "unknown symbol `PI`"),
        ];
        for (source, position, message) in cases {
            let err = Expr::parse(source, true).unwrap_err();
            assert_eq!(err.position, position, "{source:?}: {err}");
            assert!(err.message.contains(message), "{source:?}: {err}");
        }
        let err = Expr::parse("2*(1 ** 2)", true).unwrap_err();
        assert_eq!(err.to_string(), "unexpected `*` at character 7");
    }

    #[test]
    fn t_only_when_allowed() {
        let err = Expr::parse("2 * t", false).unwrap_err();
        assert_eq!(err.position, 4);
        let expected = "`t` is only allowed in the reference's `v` and `omega`";
        assert_eq!(err.message, expected);
        let err = Expr::parse("tt", false).unwrap_err();
        assert!(err.message.contains("(known: pi, e, sin,"), "{err}");
    }

    #[test]
    fn nesting_and_length_limits() {
        for (open, close) in [("(", ")"), ("-", ""), ("2^", ""), ("sin(", ")")] {
            let nest = |n| format!("{}1{}", open.repeat(n), close.repeat(n));
            assert!(Expr::parse(&nest(64), false).is_ok(), "{open}");
            let source = nest(65);
            let err = Expr::parse(&source, false).unwrap_err();
            assert_eq!(err.message, "nesting deeper than 64 levels", "{open}");
            let last = open.chars().last().unwrap();
            assert_eq!(Some(err.position), source.rfind(last), "{open}");
        }
        assert_eq!(at(&format!("{}t", "t+".repeat(499)), 1.0), 500.0);
        let err = Expr::parse(&"1+".repeat(600), false).unwrap_err();
        assert_eq!(err.position, 1000);
        assert_eq!(err.message, "expression longer than 1000 tokens");
    }

    proptest! {
        #[test]
        fn random_token_soup_never_panics(
            parts in prop::collection::vec(prop::sample::select(vec![
                "0", "1", "7", ".", "e", "E", "t", "+", "-", "*", "/", "^", "(", ")", ",", " ",
                "sin", "atan2", "min", "pi", "foo", "\u{e9}", "\n",
            ]), 0..48),
            allow_t: bool,
            t: f64,
        ) {
            if let Ok(expr) = Expr::parse(&parts.concat(), allow_t) {
                let _ = expr.eval(t);
                prop_assert!(allow_t || expr.constant().is_some());
            }
        }

        #[test]
        fn literals_round_trip_through_arithmetic(
            a in any::<f64>().prop_filter("finite", |x| x.is_finite()),
            b in any::<f64>().prop_filter("finite", |x| x.is_finite()),
        ) {
            let expr = Expr::parse(&format!("{a:?} * {b:?} + {a:?}"), false).unwrap();
            prop_assert_eq!(expr.eval(0.0).to_bits(), (a * b + a).to_bits());
        }
    }
}
