//! The expression language of metrics: parsing text into a syntax tree.
//!
//! ```text
//! expr    := or
//! or      := and ("||" and)*
//! and     := cmp ("&&" cmp)*
//! cmp     := sum (("<" | "<=" | ">" | ">=" | "==" | "!=") sum)?
//! sum     := product (("+" | "-") product)*
//! product := unary (("*" | "/") unary)*
//! unary   := ("-" | "!") unary | postfix
//! postfix := atom ("[" integer "]")*
//! atom    := number | "t" | block "." port | function "(" expr ("," expr)* ")" | "(" expr ")"
//! ```
//!
//! Every node keeps the character offset where it starts, so that errors
//! found later (unknown block, width mismatch) point into the text.

use std::fmt;

/// A syntax or resolution error inside an expression, at character offset `at`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExprError {
    /// Character offset in the expression text.
    pub at: usize,
    /// What is wrong.
    pub message: String,
    /// How to fix it, if known.
    pub help: Option<String>,
    /// The class of the problem (for the diagram error it becomes).
    pub class: ExprErrorClass,
}

/// What an [`ExprError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExprErrorClass {
    /// The text is not an expression.
    Syntax,
    /// A `block.port` names no block.
    UnknownBlock,
    /// A `block.port` names no output of the block.
    UnknownPort,
    /// Operands of different widths, or a vector where a number is needed.
    Width,
}

impl ExprError {
    pub(crate) fn new(at: usize, class: ExprErrorClass, message: impl Into<String>) -> Self {
        Self { at, message: message.into(), help: None, class }
    }

    pub(crate) fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

impl fmt::Display for ExprError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at character {}: {}", self.at + 1, self.message)
    }
}

/// Binary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`, element-wise.
    Add,
    /// `-`, element-wise.
    Sub,
    /// `*`, element-wise.
    Mul,
    /// `/`, element-wise.
    Div,
    /// `<` (numbers).
    Lt,
    /// `<=`.
    Le,
    /// `>`.
    Gt,
    /// `>=`.
    Ge,
    /// `==`.
    Eq,
    /// `!=`.
    Ne,
    /// `&&` (conditions).
    And,
    /// `||`.
    Or,
    /// `min(a, b)`, element-wise.
    Min,
    /// `max(a, b)`, element-wise.
    Max,
}

impl BinOp {
    /// True for comparisons and logic, which take and give numbers (not vectors).
    pub fn is_scalar_only(self) -> bool {
        !matches!(self, BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div | BinOp::Min | BinOp::Max)
    }

    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::And => "&&",
            BinOp::Or => "||",
            BinOp::Min => "min",
            BinOp::Max => "max",
        }
    }
}

/// A parsed expression node starting at character `at`.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// Character offset where the node starts.
    pub at: usize,
    /// The node.
    pub node: Node,
}

/// The nodes of an expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// A number.
    Num(f64),
    /// The simulated time `t` (s).
    Time,
    /// An output `block.port`.
    Signal {
        /// Block name.
        block: String,
        /// Output port name.
        port: String,
    },
    /// Element `index` of a vector.
    Index(Box<Expr>, usize),
    /// `-x`.
    Neg(Box<Expr>),
    /// `!x`.
    Not(Box<Expr>),
    /// A binary operator.
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// A function call `name(args...)`.
    Call(String, Vec<Expr>),
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Sym(&'static str),
    End,
}

const SYMBOLS: [&str; 19] =
    ["<=", ">=", "==", "!=", "&&", "||", "<", ">", "+", "-", "*", "/", "!", "(", ")", "[", "]", ",", "."];

fn lex(text: &str) -> Result<Vec<(usize, Tok)>, ExprError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit)) {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let s: String = chars[start..i].iter().collect();
            let v = s
                .parse::<f64>()
                .map_err(|_| ExprError::new(start, ExprErrorClass::Syntax, format!("`{s}` is not a number")))?;
            out.push((start, Tok::Num(v)));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((start, Tok::Ident(chars[start..i].iter().collect())));
        } else {
            let rest: String = chars[i..chars.len().min(i + 2)].iter().collect();
            let Some(sym) = SYMBOLS.iter().find(|s| rest.starts_with(**s)) else {
                let mut e = ExprError::new(i, ExprErrorClass::Syntax, format!("unexpected character `{c}`"));
                if c == '=' {
                    e = e.help("compare with `==`");
                } else if c == '&' || c == '|' {
                    e = e.help(format!("write `{c}{c}`"));
                }
                return Err(e);
            };
            out.push((i, Tok::Sym(sym)));
            i += sym.chars().count();
        }
    }
    out.push((chars.len(), Tok::End));
    Ok(out)
}

struct Parser {
    toks: Vec<(usize, Tok)>,
    i: usize,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("number `{v}`"),
        Tok::Ident(s) => format!("`{s}`"),
        Tok::Sym(s) => format!("`{s}`"),
        Tok::End => "the end of the expression".into(),
    }
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.i].1
    }

    fn at(&self) -> usize {
        self.toks[self.i].0
    }

    fn next(&mut self) -> (usize, Tok) {
        let t = self.toks[self.i].clone();
        if self.i + 1 < self.toks.len() {
            self.i += 1;
        }
        t
    }

    fn eat(&mut self, sym: &str) -> bool {
        if matches!(self.peek(), Tok::Sym(s) if *s == sym) {
            self.next();
            true
        } else {
            false
        }
    }

    fn expect(&mut self, sym: &'static str, what: &str) -> Result<(), ExprError> {
        if self.eat(sym) {
            Ok(())
        } else {
            Err(ExprError::new(
                self.at(),
                ExprErrorClass::Syntax,
                format!("expected `{sym}` {what}, found {}", describe(self.peek())),
            ))
        }
    }

    fn binary(
        &mut self,
        ops: &[(&'static str, BinOp)],
        sub: fn(&mut Self) -> Result<Expr, ExprError>,
        once: bool,
    ) -> Result<Expr, ExprError> {
        let mut lhs = sub(self)?;
        loop {
            let Some(&(_, op)) = ops.iter().find(|(s, _)| *self.peek() == Tok::Sym(s)) else { return Ok(lhs) };
            let at = self.at();
            self.next();
            let rhs = sub(self)?;
            lhs = Expr { at: lhs.at, node: Node::Binary(op, Box::new(lhs), Box::new(rhs)) };
            if once {
                if let Tok::Sym(s) = self.peek() {
                    if ops.iter().any(|(o, _)| o == s) {
                        return Err(ExprError::new(self.at(), ExprErrorClass::Syntax, "comparisons do not chain")
                            .help(format!(
                                "join them with `&&`, e.g. `a > 0 && a < 1` (the first is at character {})",
                                at + 1
                            )));
                    }
                }
                return Ok(lhs);
            }
        }
    }

    fn or(&mut self) -> Result<Expr, ExprError> {
        self.binary(&[("||", BinOp::Or)], Self::and, false)
    }

    fn and(&mut self) -> Result<Expr, ExprError> {
        self.binary(&[("&&", BinOp::And)], Self::cmp, false)
    }

    fn cmp(&mut self) -> Result<Expr, ExprError> {
        let ops = [
            ("<=", BinOp::Le),
            (">=", BinOp::Ge),
            ("==", BinOp::Eq),
            ("!=", BinOp::Ne),
            ("<", BinOp::Lt),
            (">", BinOp::Gt),
        ];
        self.binary(&ops, Self::sum, true)
    }

    fn sum(&mut self) -> Result<Expr, ExprError> {
        self.binary(&[("+", BinOp::Add), ("-", BinOp::Sub)], Self::product, false)
    }

    fn product(&mut self) -> Result<Expr, ExprError> {
        self.binary(&[("*", BinOp::Mul), ("/", BinOp::Div)], Self::unary, false)
    }

    fn unary(&mut self) -> Result<Expr, ExprError> {
        let at = self.at();
        if self.eat("-") {
            return Ok(Expr { at, node: Node::Neg(Box::new(self.unary()?)) });
        }
        if self.eat("!") {
            return Ok(Expr { at, node: Node::Not(Box::new(self.unary()?)) });
        }
        self.postfix()
    }

    fn postfix(&mut self) -> Result<Expr, ExprError> {
        let mut e = self.atom()?;
        while self.eat("[") {
            let at = self.at();
            let index = match self.next().1 {
                Tok::Num(v) if v >= 0.0 && v.fract() == 0.0 => v as usize,
                t => {
                    return Err(ExprError::new(
                        at,
                        ExprErrorClass::Syntax,
                        format!("an index is a whole number >= 0, found {}", describe(&t)),
                    ))
                }
            };
            self.expect("]", "after the index")?;
            e = Expr { at: e.at, node: Node::Index(Box::new(e), index) };
        }
        Ok(e)
    }

    fn atom(&mut self) -> Result<Expr, ExprError> {
        let (at, tok) = self.next();
        match tok {
            Tok::Num(v) => Ok(Expr { at, node: Node::Num(v) }),
            Tok::Sym("(") => {
                let e = self.or()?;
                self.expect(")", &format!("to close the `(` at character {}", at + 1))?;
                Ok(e)
            }
            Tok::Ident(name) => {
                if self.eat("(") {
                    let mut args = vec![self.or()?];
                    while self.eat(",") {
                        args.push(self.or()?);
                    }
                    self.expect(")", &format!("to close `{name}(` at character {}", at + 1))?;
                    return Ok(Expr { at, node: Node::Call(name, args) });
                }
                if self.eat(".") {
                    let pat = self.at();
                    return match self.next().1 {
                        Tok::Ident(port) => Ok(Expr { at, node: Node::Signal { block: name, port } }),
                        t => Err(ExprError::new(
                            pat,
                            ExprErrorClass::Syntax,
                            format!("expected a port name after `{name}.`, found {}", describe(&t)),
                        )),
                    };
                }
                if name == "t" {
                    return Ok(Expr { at, node: Node::Time });
                }
                Err(ExprError::new(at, ExprErrorClass::Syntax, format!("`{name}` alone is not a value")).help(format!(
                    "a signal is written `block.port` (e.g. `{name}.y`); `t` is the time; functions are called `f(x)`"
                )))
            }
            t => Err(ExprError::new(
                at,
                ExprErrorClass::Syntax,
                format!("expected a number, a signal `block.port`, `t`, a function or `(`, found {}", describe(&t)),
            )),
        }
    }
}

/// Parses `text` into a syntax tree.
pub fn parse(text: &str) -> Result<Expr, ExprError> {
    let mut p = Parser { toks: lex(text)?, i: 0 };
    if *p.peek() == Tok::End {
        return Err(ExprError::new(0, ExprErrorClass::Syntax, "the expression is empty"));
    }
    let e = p.or()?;
    if *p.peek() != Tok::End {
        return Err(ExprError::new(
            p.at(),
            ExprErrorClass::Syntax,
            format!("unexpected {} after a complete expression", describe(p.peek())),
        )
        .help("join conditions with `&&` or `||`, values with an operator"));
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sig(at: usize, b: &str, p: &str) -> Expr {
        Expr { at, node: Node::Signal { block: b.into(), port: p.into() } }
    }

    #[test]
    fn precedence_and_positions() {
        let e = parse("a.x + 2 * b.y[1] >= 3 && !c.z").unwrap();
        let Node::Binary(BinOp::And, l, r) = &e.node else { panic!("{e:?}") };
        let Node::Binary(BinOp::Ge, sum, _) = &l.node else { panic!("{l:?}") };
        let Node::Binary(BinOp::Add, a, prod) = &sum.node else { panic!("{sum:?}") };
        assert_eq!(**a, sig(0, "a", "x"));
        let Node::Binary(BinOp::Mul, two, idx) = &prod.node else { panic!("{prod:?}") };
        assert_eq!(two.node, Node::Num(2.0));
        assert_eq!(idx.node, Node::Index(Box::new(sig(10, "b", "y")), 1));
        assert_eq!(r.at, 25);
        assert!(matches!(r.node, Node::Not(_)));
    }

    #[test]
    fn numbers_time_and_calls() {
        assert_eq!(parse("1.5e-3").unwrap().node, Node::Num(1.5e-3));
        assert_eq!(parse(".5").unwrap().node, Node::Num(0.5));
        assert_eq!(parse(" t ").unwrap(), Expr { at: 1, node: Node::Time });
        let e = parse("angle_deg(n.n_c, s.normal)").unwrap();
        let Node::Call(f, args) = e.node else { panic!() };
        assert_eq!((f.as_str(), args.len(), args[1].at), ("angle_deg", 2, 17));
        assert_eq!(parse("-(1 - 2)").unwrap().at, 0);
    }

    #[test]
    fn syntax_errors_point_at_the_problem() {
        let e = parse("a.x = 1").unwrap_err();
        assert_eq!((e.at, e.help.as_deref()), (4, Some("compare with `==`")));
        let e = parse("norm(a.x").unwrap_err();
        assert_eq!(e.at, 8);
        assert!(e.message.contains("to close `norm(`"), "{}", e.message);
        assert_eq!(parse("a.").unwrap_err().at, 2);
        assert_eq!(parse("kappa >= 1").unwrap_err().at, 0);
        assert_eq!(parse("a.x b.y").unwrap_err().at, 4);
        assert_eq!(parse("0 < a.x < 1").unwrap_err().at, 8);
        assert_eq!(parse("a.x[1.5]").unwrap_err().at, 4);
        assert_eq!(parse("  ").unwrap_err().at, 0);
        assert_eq!(parse("a.x # 2").unwrap_err().at, 4);
    }
}
