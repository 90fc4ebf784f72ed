//! Out-of-process instances (`out_of_process = true` on an instance of the system file): the
//! FMU's binary is loaded only in a child process (`harness fmu-proxy`, one per instance) that
//! serves the FMI calls over a pipe, as libcosim's proxy-fmu and FMPy's remoting do. A crash of
//! the FMU (SIGSEGV, abort) kills the child only: the call returns an error naming the instance,
//! the function and the signal, and the master keeps the results so far.
//!
//! Protocol: each request and reply is a little-endian u32 length and a postcard message. The
//! child keeps the pipe on a private descriptor and points its stdout at stderr, so an FMU
//! that prints cannot corrupt the protocol. It dies with its parent (PR_SET_PDEATHSIG) and
//! ignores SIGINT/SIGTERM (the parent decides when the run ends).

use super::logger::Logging;
use super::{Fmu, Instance, StepOutcome};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

#[derive(Serialize, Deserialize)]
enum Request {
    Instantiate { fmu: PathBuf, name: String, log: Logging },
    SetDebugLogging(bool, Vec<String>),
    SetupExperiment { tolerance: Option<f64>, start: f64, stop: Option<f64> },
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    SetReal(Vec<u32>, Vec<f64>),
    GetReal(Vec<u32>),
    SetInteger(Vec<u32>, Vec<i32>),
    GetInteger(Vec<u32>),
    SetBoolean(Vec<u32>, Vec<i32>),
    GetBoolean(Vec<u32>),
    SetString(Vec<u32>, Vec<String>),
    GetString(Vec<u32>),
    Reset,
    SetRealInputDerivatives(Vec<u32>, Vec<i32>, Vec<f64>),
    DoStep(f64, f64),
    Terminated,
    RecentLog,
}

#[derive(Serialize, Deserialize)]
enum Reply {
    Done,
    Dir(PathBuf),
    Reals(Vec<f64>),
    Ints(Vec<i32>),
    Strings(Vec<String>),
    Discarded(bool),
    Flag(bool),
    Log(Vec<String>),
    Fmi { function: String, status: String, log: Vec<String> },
    Failed(String),
}

/// The FMI function names an error can carry (Error::Fmi holds a &'static str).
const FUNCTIONS: [&str; 18] = [
    "fmi2Instantiate",
    "fmi2SetDebugLogging",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2SetReal",
    "fmi2GetReal",
    "fmi2SetInteger",
    "fmi2GetInteger",
    "fmi2SetBoolean",
    "fmi2GetBoolean",
    "fmi2SetString",
    "fmi2GetString",
    "fmi2Reset",
    "fmi2SetRealInputDerivatives",
    "fmi2DoStep",
    "fmi2GetBooleanStatus",
];

fn static_name(f: &str) -> &'static str {
    FUNCTIONS.iter().find(|&&n| n == f).copied().unwrap_or("an FMI function")
}

fn write_frame(w: &mut impl Write, msg: &impl Serialize) -> std::io::Result<()> {
    let bytes = postcard::to_allocvec(msg).map_err(std::io::Error::other)?;
    w.write_all(&(bytes.len() as u32).to_le_bytes())?;
    w.write_all(&bytes)?;
    w.flush()
}

/// None at a clean end of the stream.
fn read_frame<T: for<'de> Deserialize<'de>>(r: &mut impl Read, buf: &mut Vec<u8>) -> std::io::Result<Option<T>> {
    let mut len = [0u8; 4];
    match r.read_exact(&mut len) {
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
        r => r?,
    }
    buf.resize(u32::from_le_bytes(len) as usize, 0);
    r.read_exact(buf)?;
    postcard::from_bytes(buf).map(Some).map_err(std::io::Error::other)
}

/// The program that serves `fmu-proxy`: $HARNESS_FMU_PROXY, else the running executable (the
/// harness binary).
fn program() -> Result<PathBuf> {
    match std::env::var_os("HARNESS_FMU_PROXY") {
        Some(p) => Ok(PathBuf::from(p)),
        None => std::env::current_exe().map_err(|e| Error::Other(format!("cannot find the harness executable for an out-of-process FMU: {e}"))),
    }
}

/// An instance in a child process.
pub struct Remote {
    name: String,
    child: Child,
    /// None once closed (on drop).
    to: Option<BufWriter<ChildStdin>>,
    from: BufReader<ChildStdout>,
    buf: Vec<u8>,
    /// Where the child unpacked the FMU (removed here if the child cannot).
    dir: PathBuf,
    /// The child has died (or sent garbage): nothing more is sent.
    dead: Option<String>,
}

impl Remote {
    pub fn spawn(fmu: &Path, name: &str, log: impl Into<Logging>) -> Result<Remote> {
        let log = log.into();
        let exe = program()?;
        let mut child = Command::new(&exe)
            .arg("fmu-proxy")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| Error::Other(format!("instance '{name}': cannot start the FMU proxy {} fmu-proxy: {e}", exe.display())))?;
        let (to, from) = (child.stdin.take().expect("piped"), child.stdout.take().expect("piped"));
        let mut r = Remote { name: name.to_string(), child, to: Some(BufWriter::new(to)), from: BufReader::new(from), buf: Vec::new(), dir: PathBuf::new(), dead: None };
        match r.call("fmi2Instantiate", &Request::Instantiate { fmu: std::path::absolute(fmu).unwrap_or(fmu.to_path_buf()), name: name.to_string(), log })? {
            Reply::Dir(d) => r.dir = d,
            other => return Err(r.unexpected("fmi2Instantiate", other)),
        }
        Ok(r)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn unpacked_dir(&self) -> &Path {
        &self.dir
    }

    fn call(&mut self, function: &'static str, req: &Request) -> Result<Reply> {
        if let Some(how) = &self.dead {
            return Err(Error::Fmi { instance: self.name.clone(), function, status: format!("not called: the FMU's process {how} before"), log: vec![] });
        }
        let sent = match self.to.as_mut() {
            Some(to) => write_frame(to, req),
            None => Err(std::io::ErrorKind::BrokenPipe.into()),
        };
        let reply = sent.and_then(|_| read_frame::<Reply>(&mut self.from, &mut self.buf));
        match reply {
            Ok(Some(Reply::Fmi { function: f, status, log })) => Err(Error::Fmi { instance: self.name.clone(), function: static_name(&f), status, log }),
            Ok(Some(Reply::Failed(m))) => Err(Error::Other(format!("{} (out of process): {m}", self.name))),
            Ok(Some(r)) => Ok(r),
            Ok(None) | Err(_) => Err(self.died(function)),
        }
    }

    #[cold]
    fn died(&mut self, function: &'static str) -> Error {
        // The pipe closed: the child is gone or going; its exit status says how.
        let how = match self.child.wait() {
            Ok(s) => {
                use std::os::unix::process::ExitStatusExt;
                match (s.signal(), s.code()) {
                    (Some(sig), _) => format!("was killed by signal {sig}{}", signal_name(sig)),
                    (None, Some(c)) => format!("exited with code {c}"),
                    _ => "ended".to_string(),
                }
            }
            Err(e) => format!("could not be waited for ({e})"),
        };
        let _ = std::fs::remove_dir_all(&self.dir);
        self.dead = Some(how.clone());
        Error::Fmi { instance: self.name.clone(), function, status: format!("no answer: the FMU's process {how} (out_of_process = true: the master is intact)"), log: vec![] }
    }

    fn unexpected(&mut self, function: &'static str, _reply: Reply) -> Error {
        self.dead = Some("sent an unexpected reply".into());
        let _ = self.child.kill();
        Error::Fmi { instance: self.name.clone(), function, status: "an unexpected reply from the FMU's process".into(), log: vec![] }
    }

    fn done(&mut self, function: &'static str, req: &Request) -> Result<()> {
        match self.call(function, req)? {
            Reply::Done => Ok(()),
            other => Err(self.unexpected(function, other)),
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        self.done("fmi2SetDebugLogging", &Request::SetDebugLogging(on, categories.iter().map(|c| c.to_string()).collect()))
    }
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Result<()> {
        self.done("fmi2SetupExperiment", &Request::SetupExperiment { tolerance, start, stop })
    }
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.done("fmi2EnterInitializationMode", &Request::EnterInitializationMode)
    }
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        self.done("fmi2ExitInitializationMode", &Request::ExitInitializationMode)
    }
    pub fn terminate(&mut self) -> Result<()> {
        self.done("fmi2Terminate", &Request::Terminate)
    }
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.done("fmi2SetReal", &Request::SetReal(vrs.to_vec(), values.to_vec()))
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.done("fmi2SetInteger", &Request::SetInteger(vrs.to_vec(), values.to_vec()))
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.done("fmi2SetBoolean", &Request::SetBoolean(vrs.to_vec(), values.to_vec()))
    }
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()> {
        self.done("fmi2SetString", &Request::SetString(vrs.to_vec(), values.iter().map(|s| s.to_string()).collect()))
    }
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        match self.call("fmi2GetString", &Request::GetString(vrs.to_vec()))? {
            Reply::Strings(v) if v.len() == vrs.len() => Ok(v),
            other => Err(self.unexpected("fmi2GetString", other)),
        }
    }
    pub fn reset(&mut self) -> Result<()> {
        self.done("fmi2Reset", &Request::Reset)
    }
    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Result<()> {
        self.done("fmi2SetRealInputDerivatives", &Request::SetRealInputDerivatives(vrs.to_vec(), orders.to_vec(), values.to_vec()))
    }

    fn values<T: Copy>(&mut self, function: &'static str, req: Request, out: &mut [T], pick: fn(Reply) -> std::result::Result<Vec<T>, Reply>) -> Result<()> {
        let reply = self.call(function, &req)?;
        match pick(reply) {
            Ok(v) if v.len() == out.len() => {
                out.copy_from_slice(&v);
                Ok(())
            }
            Ok(_) => Err(self.unexpected(function, Reply::Done)),
            Err(other) => Err(self.unexpected(function, other)),
        }
    }
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        self.values("fmi2GetReal", Request::GetReal(vrs.to_vec()), out, |r| if let Reply::Reals(v) = r { Ok(v) } else { Err(r) })
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        self.values("fmi2GetInteger", Request::GetInteger(vrs.to_vec()), out, |r| if let Reply::Ints(v) = r { Ok(v) } else { Err(r) })
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        self.values("fmi2GetBoolean", Request::GetBoolean(vrs.to_vec()), out, |r| if let Reply::Ints(v) = r { Ok(v) } else { Err(r) })
    }

    pub fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome> {
        match self.call("fmi2DoStep", &Request::DoStep(time, step))? {
            Reply::Discarded(false) => Ok(StepOutcome::Completed),
            Reply::Discarded(true) => Ok(StepOutcome::Discarded),
            other => Err(self.unexpected("fmi2DoStep", other)),
        }
    }

    pub fn terminated(&mut self) -> bool {
        matches!(self.call("fmi2GetBooleanStatus", &Request::Terminated), Ok(Reply::Flag(true)))
    }

    pub fn recent_log(&mut self) -> Vec<String> {
        match self.call("fmi2DoStep", &Request::RecentLog) {
            Ok(Reply::Log(l)) => l,
            _ => vec![],
        }
    }
}

impl Drop for Remote {
    fn drop(&mut self) {
        // Closing the pipe ends the child's loop: it frees the instance and removes its files.
        // One that does not end (a hung call) is killed.
        drop(self.to.take());
        let t0 = std::time::Instant::now();
        while self.dead.is_none() && t0.elapsed() < std::time::Duration::from_secs(2) {
            if let Ok(Some(_)) = self.child.try_wait() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGSEGV => " (SIGSEGV)",
        libc::SIGABRT => " (SIGABRT)",
        libc::SIGBUS => " (SIGBUS)",
        libc::SIGFPE => " (SIGFPE)",
        libc::SIGILL => " (SIGILL)",
        libc::SIGKILL => " (SIGKILL)",
        _ => "",
    }
}

/// The child side: serves one instance until the parent closes the pipe.
pub fn serve() -> Result<()> {
    use std::os::fd::FromRawFd;
    // SAFETY: plain system calls on this process's own descriptors and signal dispositions.
    let out = unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
        libc::signal(libc::SIGINT, libc::SIG_IGN);
        libc::signal(libc::SIGTERM, libc::SIG_IGN);
        let fd = libc::dup(1);
        if fd < 0 || libc::dup2(2, 1) < 0 {
            return Err(Error::Other("fmu-proxy: cannot set up its descriptors".into()));
        }
        std::fs::File::from_raw_fd(fd)
    };
    let mut to = BufWriter::new(out);
    let mut from = BufReader::new(std::io::stdin().lock());
    let mut buf = Vec::new();
    let mut slot: Option<Instance> = None;
    let io = |e: std::io::Error| Error::Other(format!("fmu-proxy: {e}"));
    while let Some(req) = read_frame::<Request>(&mut from, &mut buf).map_err(io)? {
        let reply = match handle(&mut slot, req) {
            Ok(r) => r,
            Err(Error::Fmi { function, status, log, .. }) => Reply::Fmi { function: function.to_string(), status, log },
            Err(e) => Reply::Failed(e.to_string()),
        };
        write_frame(&mut to, &reply).map_err(io)?;
    }
    Ok(())
}

fn handle(slot: &mut Option<Instance>, req: Request) -> Result<Reply> {
    if let Request::Instantiate { fmu, name, log } = req {
        let f = Fmu::load(&fmu)?;
        let i = f.instantiate(&name, log)?;
        let dir = i.unpacked_dir().to_path_buf();
        *slot = Some(i);
        return Ok(Reply::Dir(dir));
    }
    let Some(i) = slot.as_mut() else { return Err(Error::Other("no instance yet".into())) };
    Ok(match req {
        Request::Instantiate { .. } => unreachable!("handled above"),
        Request::SetDebugLogging(on, c) => i.set_debug_logging(on, &c.iter().map(String::as_str).collect::<Vec<_>>()).map(|_| Reply::Done)?,
        Request::SetupExperiment { tolerance, start, stop } => i.setup_experiment(tolerance, start, stop).map(|_| Reply::Done)?,
        Request::EnterInitializationMode => i.enter_initialization_mode().map(|_| Reply::Done)?,
        Request::ExitInitializationMode => i.exit_initialization_mode().map(|_| Reply::Done)?,
        Request::Terminate => i.terminate().map(|_| Reply::Done)?,
        Request::SetReal(v, x) => i.set_real(&v, &x).map(|_| Reply::Done)?,
        Request::SetInteger(v, x) => i.set_integer(&v, &x).map(|_| Reply::Done)?,
        Request::SetBoolean(v, x) => i.set_boolean(&v, &x).map(|_| Reply::Done)?,
        Request::SetString(v, x) => i.set_string(&v, &x.iter().map(String::as_str).collect::<Vec<_>>()).map(|_| Reply::Done)?,
        Request::SetRealInputDerivatives(v, o, x) => i.set_real_input_derivatives(&v, &o, &x).map(|_| Reply::Done)?,
        Request::GetReal(v) => {
            let mut out = vec![0.0; v.len()];
            i.get_real(&v, &mut out)?;
            Reply::Reals(out)
        }
        Request::GetInteger(v) => {
            let mut out = vec![0; v.len()];
            i.get_integer(&v, &mut out)?;
            Reply::Ints(out)
        }
        Request::GetBoolean(v) => {
            let mut out = vec![0; v.len()];
            i.get_boolean(&v, &mut out)?;
            Reply::Ints(out)
        }
        Request::GetString(v) => Reply::Strings(i.get_string(&v)?),
        Request::Reset => i.reset().map(|_| Reply::Done)?,
        Request::DoStep(t, h) => Reply::Discarded(i.do_step(t, h)? == StepOutcome::Discarded),
        Request::Terminated => Reply::Flag(i.terminated()),
        Request::RecentLog => Reply::Log(i.recent_log()),
    })
}

/// An instance the master drives: in this process, or in a child process ([`Remote`]).
pub enum Slave {
    Local(Instance),
    Remote(Box<Remote>),
}

macro_rules! forward {
    ($self:ident . $m:ident ( $($a:expr),* )) => {
        match $self {
            Slave::Local(i) => i.$m($($a),*),
            Slave::Remote(r) => r.$m($($a),*),
        }
    };
}

impl Slave {
    pub fn name(&self) -> &str {
        forward!(self.name())
    }
    pub fn unpacked_dir(&self) -> &Path {
        forward!(self.unpacked_dir())
    }
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        forward!(self.set_debug_logging(on, categories))
    }
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Result<()> {
        forward!(self.setup_experiment(tolerance, start, stop))
    }
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        forward!(self.enter_initialization_mode())
    }
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        forward!(self.exit_initialization_mode())
    }
    pub fn terminate(&mut self) -> Result<()> {
        forward!(self.terminate())
    }
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        forward!(self.set_real(vrs, values))
    }
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        forward!(self.get_real(vrs, out))
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        forward!(self.set_integer(vrs, values))
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        forward!(self.get_integer(vrs, out))
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        forward!(self.set_boolean(vrs, values))
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        forward!(self.get_boolean(vrs, out))
    }
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()> {
        forward!(self.set_string(vrs, values))
    }
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        forward!(self.get_string(vrs))
    }
    pub fn reset(&mut self) -> Result<()> {
        forward!(self.reset())
    }
    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Result<()> {
        forward!(self.set_real_input_derivatives(vrs, orders, values))
    }
    #[inline]
    pub fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome> {
        forward!(self.do_step(time, step))
    }
    pub fn terminated(&mut self) -> bool {
        forward!(self.terminated())
    }
    pub fn recent_log(&mut self) -> Vec<String> {
        forward!(self.recent_log())
    }
}
