//! `bha-server health`: a readiness probe that needs no external binary. It asks a running
//! server's `grpc.health.v1` service whether `bha.v1.Coordinator` is serving and exits 0 if so,
//! 1 otherwise (unreachable, not serving, timed out), with the reason on stderr. The compose
//! healthcheck and the Kubernetes exec probes run it inside the image.

use std::process::ExitCode;
use std::time::Duration;

use anyhow::{bail, Context};
use tonic::transport::{Certificate, ClientTlsConfig, Endpoint};
use tonic_health::pb::health_check_response::ServingStatus;
use tonic_health::pb::health_client::HealthClient;
use tonic_health::pb::HealthCheckRequest;

use bha_proto::v1 as pb;
use bha_proto::v1::coordinator_client::CoordinatorClient;

use crate::cli::HealthArgs;

/// A validated probe: where to ask, about what, for how long.
struct Probe {
    endpoint: Endpoint,
    url: String,
    service: String,
    timeout: Duration,
    token: Option<String>,
}

pub fn run(args: HealthArgs) -> anyhow::Result<ExitCode> {
    let probe = Probe::from_args(args)?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("start the async runtime")?;
    match runtime.block_on(probe.check()) {
        Ok(()) => {
            println!("{}: {} is serving", probe.url, probe.service);
            // The build is information: a server that does not say it is still ready.
            match runtime.block_on(probe.info()) {
                Ok(info) => println!("{}", describe(&info)),
                Err(why) => println!("server build: not known ({why:#})"),
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(why) => {
            eprintln!("{}: {} is not ready: {why:#}", probe.url, probe.service);
            Ok(ExitCode::FAILURE)
        }
    }
}

impl Probe {
    fn from_args(args: HealthArgs) -> anyhow::Result<Probe> {
        if args.timeout_ms == 0 {
            bail!("--timeout-ms 0: the probe needs some time to answer");
        }
        // `HOST:PORT` is plaintext HTTP/2; a URL says its scheme itself.
        let url = if args.addr.contains("://") {
            args.addr.clone()
        } else {
            format!("http://{}", args.addr)
        };
        let timeout = Duration::from_millis(args.timeout_ms);
        let mut endpoint = Endpoint::from_shared(url.clone())
            .with_context(|| format!("--addr {}: not an address or URL", args.addr))?
            .connect_timeout(timeout)
            .timeout(timeout);
        match (&args.tls_ca, url.starts_with("https://")) {
            (Some(path), true) => {
                let pem = std::fs::read(path).with_context(|| {
                    format!("--tls-ca {}: cannot read the file", path.display())
                })?;
                let mut tls = ClientTlsConfig::new().ca_certificate(Certificate::from_pem(pem));
                if let Some(domain) = &args.tls_domain {
                    tls = tls.domain_name(domain.clone());
                }
                endpoint = endpoint.tls_config(tls).context("TLS settings")?;
            }
            (Some(_), false) => bail!("--tls-ca given but --addr {url} is not an https:// URL"),
            (None, true) => {
                bail!("--addr {url} is https://: give the server's certificate authority with --tls-ca")
            }
            (None, false) => {}
        }
        Ok(Probe {
            endpoint,
            url,
            service: args.service,
            timeout,
            token: args.token,
        })
    }

    /// One health check, bounded by the timeout as a whole (connect and call).
    async fn check(&self) -> anyhow::Result<()> {
        let call = async {
            let channel = self.endpoint.connect().await.context("cannot connect")?;
            let response = HealthClient::new(channel)
                .check(HealthCheckRequest {
                    service: self.service.clone(),
                })
                .await
                .map_err(|status| anyhow::anyhow!("{}: {}", status.code(), status.message()))?;
            let status = response.into_inner().status();
            anyhow::ensure!(
                status == ServingStatus::Serving,
                "the server answers {}",
                status.as_str_name()
            );
            Ok(())
        };
        tokio::time::timeout(self.timeout, call)
            .await
            .map_err(|_| anyhow::anyhow!("no answer within {} ms", self.timeout.as_millis()))?
    }

    /// The server's build, versions and machine (`bha.v1.Coordinator/Info`), with the token if
    /// one was given.
    async fn info(&self) -> anyhow::Result<pb::ServerInfo> {
        let call = async {
            let channel = self.endpoint.connect().await.context("cannot connect")?;
            let mut request = tonic::Request::new(pb::InfoRequest {});
            if let Some(token) = &self.token {
                let value: tonic::metadata::MetadataValue<tonic::metadata::Ascii> =
                    format!("Bearer {token}")
                        .parse()
                        .context("the token is not valid metadata")?;
                request.metadata_mut().insert("authorization", value);
            }
            let response = CoordinatorClient::new(channel)
                .info(request)
                .await
                .map_err(|status| anyhow::anyhow!("{}: {}", status.code(), status.message()))?;
            Ok(response.into_inner())
        };
        tokio::time::timeout(self.timeout, call)
            .await
            .map_err(|_| anyhow::anyhow!("no answer within {} ms", self.timeout.as_millis()))?
    }
}

/// One line naming the server's build: `server: bha-server 0.1.0, commit 763e7215 (dirty:
/// false), release, engine 1 (avx2), protocol 1, machine MODEL (N cores)`.
fn describe(info: &pb::ServerInfo) -> String {
    format!(
        "server: bha-server {}, commit {} (dirty: {}), {}, {}, engine {} ({}), protocol {}, \
         machine {} ({} cores)",
        info.version,
        info.commit,
        info.dirty,
        info.rustc,
        info.profile,
        info.engine_version,
        info.engine_isa,
        info.protocol,
        info.cpu_model,
        info.cores
    )
}
