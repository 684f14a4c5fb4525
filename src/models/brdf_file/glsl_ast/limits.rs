//! The checks made on the text before it is parsed: the compile budget (size, lines, nesting,
//! tokens in one statement) and the refusal of preprocessor directives. They bound the depth
//! of the syntax tree, so that neither the parser nor the passes over its tree can run out of
//! stack on hostile input.

use super::SourceError;

/// At most this many lines in a shader block.
pub const MAX_LINES: usize = 2000;
/// At most this many bytes in a shader block.
pub const MAX_BYTES: usize = 64 * 1024;
/// At most this deep a nesting of parentheses, braces and brackets together.
pub const MAX_NESTING: usize = 64;
/// At most this many tokens between two `;` (outside parentheses), `{` or `}`.
pub const MAX_STATEMENT_TOKENS: usize = 1024;

pub const PREPROCESSOR: &str = "preprocessor directives are not accepted in a .brdf shader; write a function or a const instead";

/// The size, line, nesting and statement budgets, and no `#` outside comments.
pub fn check(src: &str) -> Result<(), SourceError> {
    if src.len() > MAX_BYTES {
        let msg = format!("the shader is {} bytes long; a .brdf shader may have at most {MAX_BYTES} bytes (64 KiB)", src.len());
        return Err(SourceError::new(1, 1, msg));
    }
    // A NUL or other control character has no place in GLSL source (glslang's C interface
    // would take a NUL for the end of the text), comments included.
    if let Some((at, c)) = src.char_indices().find(|&(_, c)| c.is_control() && !matches!(c, '\n' | '\r' | '\t')) {
        return Err(SourceError::at(src, at, format!("a control character (U+{:04X}) is not accepted in a .brdf shader", c as u32)));
    }
    let lines = src.lines().count();
    if lines > MAX_LINES {
        let msg = format!("the shader has {lines} lines; a .brdf shader may have at most {MAX_LINES}");
        return Err(SourceError::new(MAX_LINES + 1, 1, msg));
    }
    Scan::new(src).run()
}

struct Scan<'a> {
    b: &'a [u8],
    i: usize,
    line: usize,
    line_start: usize,
    /// The open brackets, each with its line and column.
    open: Vec<(u8, usize, usize)>,
    tokens: usize,
    statement: (usize, usize),
}

impl<'a> Scan<'a> {
    fn new(src: &'a str) -> Self {
        Scan { b: src.as_bytes(), i: 0, line: 1, line_start: 0, open: Vec::new(), tokens: 0, statement: (1, 1) }
    }

    fn col(&self) -> usize {
        self.i - self.line_start + 1
    }

    fn run(mut self) -> Result<(), SourceError> {
        while self.i < self.b.len() {
            let c = self.b[self.i];
            match c {
                b'\n' => {
                    self.i += 1;
                    self.line += 1;
                    self.line_start = self.i;
                }
                b'/' if self.b.get(self.i + 1) == Some(&b'/') => self.line_comment(),
                b'/' if self.b.get(self.i + 1) == Some(&b'*') => self.block_comment(),
                b'#' => return Err(SourceError::new(self.line, self.col(), PREPROCESSOR.into())),
                c if c.is_ascii_whitespace() => self.i += 1,
                c if c.is_ascii_alphanumeric() || c == b'_' || c == b'.' => {
                    self.token()?;
                    while self.i < self.b.len() && (self.b[self.i].is_ascii_alphanumeric() || matches!(self.b[self.i], b'_' | b'.')) {
                        self.i += 1;
                    }
                }
                _ => {
                    self.punct(c)?;
                    self.i += 1;
                }
            }
        }
        Ok(())
    }

    fn line_comment(&mut self) {
        while self.i < self.b.len() && self.b[self.i] != b'\n' {
            self.i += 1;
        }
    }

    fn block_comment(&mut self) {
        self.i += 2;
        while self.i < self.b.len() && !(self.b[self.i] == b'*' && self.b.get(self.i + 1) == Some(&b'/')) {
            if self.b[self.i] == b'\n' {
                self.line += 1;
                self.line_start = self.i + 1;
            }
            self.i += 1;
        }
        self.i = (self.i + 2).min(self.b.len());
    }

    /// One more token in the current statement.
    fn token(&mut self) -> Result<(), SourceError> {
        if self.tokens == 0 {
            self.statement = (self.line, self.col());
        }
        self.tokens += 1;
        if self.tokens > MAX_STATEMENT_TOKENS {
            let (line, col) = self.statement;
            let msg =
                format!("this statement has more than {MAX_STATEMENT_TOKENS} tokens (the compile budget of a .brdf shader); split it");
            return Err(SourceError::new(line, col, msg));
        }
        Ok(())
    }

    fn punct(&mut self, c: u8) -> Result<(), SourceError> {
        // A `;` inside parentheses (a for-loop's header) does not end the statement.
        let in_parens = self.open.last().is_some_and(|o| o.0 == b'(');
        match c {
            b'{' | b'}' => self.tokens = 0,
            b';' if !in_parens => self.tokens = 0,
            _ => self.token()?,
        }
        match c {
            b'(' | b'[' | b'{' => {
                self.open.push((c, self.line, self.col()));
                if self.open.len() > MAX_NESTING {
                    let msg = format!(
                        "nesting deeper than {MAX_NESTING} parentheses, braces and brackets (the compile budget of a .brdf shader)"
                    );
                    return Err(SourceError::new(self.line, self.col(), msg));
                }
            }
            b')' | b']' | b'}' => {
                // Unbalanced closers are left to the parser, which names them.
                self.open.pop();
            }
            _ => {}
        }
        Ok(())
    }
}
