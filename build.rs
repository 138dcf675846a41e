//! Tells the integration tests whether a PostgreSQL server is given for them.
//!
//! With `LUGDEM_TEST_POSTGRES_URL` set, `cfg(lugdem_test_postgres)` is on and the PostgreSQL tests
//! run; without it they are `#[ignore]`d, so `cargo test` reports them as ignored rather than
//! passing them unrun. `LUGDEM_TEST_POSTGRES_RESTART` (the command restarting that server) turns on
//! `cfg(lugdem_test_postgres_restart)` for the restart test. `LUGDEM_REQUIRE_POSTGRES=1` (as in
//! `.ci/run`) with no URL fails the build. The library and the binary use neither cfg (cargo still
//! rebuilds them when one of these variables changes).

fn set(var: &str) -> bool {
    std::env::var(var).is_ok_and(|v| !v.is_empty())
}

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    // `sqlx::migrate!` embeds migrations/ at compile time; without this, a change to the
    // migrations alone would leave a binary with the old set (a rerun build script rebuilds the
    // crate)
    println!("cargo::rerun-if-changed=migrations");
    for var in [
        "LUGDEM_TEST_POSTGRES_URL",
        "LUGDEM_TEST_POSTGRES_RESTART",
        "LUGDEM_REQUIRE_POSTGRES",
    ] {
        println!("cargo::rerun-if-env-changed={var}");
    }
    println!("cargo::rustc-check-cfg=cfg(lugdem_test_postgres)");
    println!("cargo::rustc-check-cfg=cfg(lugdem_test_postgres_restart)");
    let postgres = set("LUGDEM_TEST_POSTGRES_URL");
    if std::env::var("LUGDEM_REQUIRE_POSTGRES").as_deref() == Ok("1") {
        assert!(
            postgres,
            "LUGDEM_REQUIRE_POSTGRES=1 but LUGDEM_TEST_POSTGRES_URL is unset: the PostgreSQL \
             tests would be ignored (start a server with .ci/postgres.sh's pg_start)"
        );
        assert!(
            set("LUGDEM_TEST_POSTGRES_RESTART"),
            "LUGDEM_REQUIRE_POSTGRES=1 but LUGDEM_TEST_POSTGRES_RESTART is unset"
        );
    }
    if postgres {
        println!("cargo::rustc-cfg=lugdem_test_postgres");
        if set("LUGDEM_TEST_POSTGRES_RESTART") {
            println!("cargo::rustc-cfg=lugdem_test_postgres_restart");
        }
    }
}
