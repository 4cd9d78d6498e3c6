//! A small HTTP/1.1 client for the dashboard tests (loopback only, no external crate): plain
//! requests read to the end, and a server-sent event stream read one event at a time. Bodies may
//! come with a length or chunked.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

/// How long one read may block (a safety net: streams send at least every second).
const READ_TIMEOUT: Duration = Duration::from_secs(30);

/// A response.
#[derive(Debug)]
pub struct Response {
    /// The status code.
    pub status: u16,
    /// The headers, names in lower case.
    pub headers: Vec<(String, String)>,
    /// The body, as text.
    pub body: String,
}

impl Response {
    /// The value of header `name` (lower case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The body as JSON.
    ///
    /// # Panics
    /// If it is not JSON.
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.body))
    }
}

fn connect(addr: SocketAddr, path: &str, bearer: Option<&str>) -> BufReader<TcpStream> {
    let mut stream = TcpStream::connect(addr).unwrap_or_else(|e| panic!("connect {addr}: {e}"));
    stream.set_read_timeout(Some(READ_TIMEOUT)).unwrap();
    let auth = bearer.map_or_else(String::new, |t| format!("Authorization: Bearer {t}\r\n"));
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\n{auth}Connection: close\r\n\r\n"
    )
    .unwrap();
    BufReader::new(stream)
}

fn line(reader: &mut impl BufRead) -> String {
    let mut l = String::new();
    reader.read_line(&mut l).expect("read a line");
    l.trim_end_matches(['\r', '\n']).to_string()
}

fn head(reader: &mut impl BufRead) -> (u16, Vec<(String, String)>) {
    let status_line = line(reader);
    let status = status_line
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("not an HTTP status line: {status_line:?}"));
    let mut headers = Vec::new();
    loop {
        let l = line(reader);
        if l.is_empty() {
            break;
        }
        if let Some((n, v)) = l.split_once(':') {
            headers.push((n.trim().to_ascii_lowercase(), v.trim().to_string()));
        }
    }
    (status, headers)
}

/// The body's bytes: chunked, by length, or to the end.
struct Body<R> {
    reader: R,
    chunked: bool,
    left_in_chunk: usize,
    done: bool,
}

impl<R: BufRead> Read for Body<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.done {
            return Ok(0);
        }
        if !self.chunked {
            return self.reader.read(buf);
        }
        if self.left_in_chunk == 0 {
            let mut size = String::new();
            self.reader.read_line(&mut size)?;
            let size = size.trim();
            if size.is_empty() {
                self.reader.read_line(&mut String::new())?;
                return self.read(buf);
            }
            let n = usize::from_str_radix(size.split(';').next().unwrap_or(""), 16)
                .map_err(|e| std::io::Error::other(format!("chunk size {size:?}: {e}")))?;
            if n == 0 {
                self.done = true;
                return Ok(0);
            }
            self.left_in_chunk = n;
        }
        let want = buf.len().min(self.left_in_chunk);
        let got = self.reader.read(&mut buf[..want])?;
        if got == 0 {
            self.done = true;
        }
        self.left_in_chunk -= got;
        if self.left_in_chunk == 0 {
            self.reader.read_line(&mut String::new())?;
        }
        Ok(got)
    }
}

/// `GET path` with an optional bearer token, read to the end.
pub fn get(addr: SocketAddr, path: &str, bearer: Option<&str>) -> Response {
    let mut reader = connect(addr, path, bearer);
    let (status, headers) = head(&mut reader);
    let chunked = headers
        .iter()
        .any(|(n, v)| n == "transfer-encoding" && v.contains("chunked"));
    let length = headers
        .iter()
        .find(|(n, _)| n == "content-length")
        .and_then(|(_, v)| v.parse::<u64>().ok());
    let mut body = Vec::new();
    let mut b = Body {
        reader: &mut reader,
        chunked,
        left_in_chunk: 0,
        done: false,
    };
    match length {
        Some(n) if !chunked => {
            b.take(n).read_to_end(&mut body).expect("read the body");
        }
        _ => {
            b.read_to_end(&mut body).expect("read the body");
        }
    }
    Response {
        status,
        headers,
        body: String::from_utf8_lossy(&body).into_owned(),
    }
}

/// An open server-sent event stream.
pub struct EventStream {
    reader: BufReader<Body<BufReader<TcpStream>>>,
    /// The response's status.
    pub status: u16,
}

impl EventStream {
    /// Opens `path` as an event stream.
    pub fn open(addr: SocketAddr, path: &str, bearer: Option<&str>) -> EventStream {
        let mut reader = connect(addr, path, bearer);
        let (status, headers) = head(&mut reader);
        let chunked = headers
            .iter()
            .any(|(n, v)| n == "transfer-encoding" && v.contains("chunked"));
        EventStream {
            reader: BufReader::new(Body {
                reader,
                chunked,
                left_in_chunk: 0,
                done: false,
            }),
            status,
        }
    }

    /// The next event: its name and data (comments and keep-alives skipped); `None` when the
    /// stream ends.
    pub fn next_event(&mut self) -> Option<(String, String)> {
        let (mut name, mut data) = (String::from("message"), String::new());
        let mut any = false;
        loop {
            let mut l = String::new();
            if self.reader.read_line(&mut l).ok()? == 0 {
                return None;
            }
            let l = l.trim_end_matches(['\r', '\n']);
            if l.is_empty() {
                if any {
                    return Some((name, data));
                }
                continue;
            }
            if let Some(v) = l.strip_prefix("event:") {
                name = v.trim().to_string();
                any = true;
            } else if let Some(v) = l.strip_prefix("data:") {
                if !data.is_empty() {
                    data.push('\n');
                }
                data.push_str(v.strip_prefix(' ').unwrap_or(v));
                any = true;
            }
        }
    }

    /// The next `update` event's data as JSON.
    ///
    /// # Panics
    /// If the stream ends first or the data is not JSON.
    pub fn next_update(&mut self) -> serde_json::Value {
        loop {
            let (name, data) = self.next_event().expect("the event stream ended");
            if name == "update" {
                return serde_json::from_str(&data)
                    .unwrap_or_else(|e| panic!("update is not JSON ({e}): {data}"));
            }
        }
    }

    /// Reads updates until one satisfies `ok` (at most `max` of them), and returns it.
    ///
    /// # Panics
    /// If none of `max` updates does; `what` says what was awaited.
    pub fn until(
        &mut self,
        max: usize,
        what: &str,
        ok: impl Fn(&serde_json::Value) -> bool,
    ) -> serde_json::Value {
        let mut last = serde_json::Value::Null;
        for _ in 0..max {
            last = self.next_update();
            if ok(&last) {
                return last;
            }
        }
        panic!("no update showed {what} within {max} updates; the last: {last}");
    }
}
