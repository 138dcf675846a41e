//! Settled beds shared through the store: a worker with an empty file cache (another machine)
//! takes the bed another worker settled instead of settling it again, and two workers wanting the
//! same new bed at the same moment settle it once. On each backend.

use lugdem::queue::beds::{obtain, BedSource};
use lugdem::store::{beds, Store};

use crate::each_backend;

each_backend!(
    a_worker_on_another_machine_takes_the_settled_bed_from_the_store,
    |url| async move {
        let store = Store::open(url).await.unwrap();
        let (here, there) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let spec = lugdem::dem::presets::bed("quick-standard").unwrap();
        let key = lugdem::bedfile::spec_key(&spec);
        assert!(!beds::exists(&store, &key).await.unwrap());
        let (a, from_a) = obtain(&store, here.path(), &spec, &|_| {}).await.unwrap();
        assert_eq!(from_a, BedSource::Settled, "{url}");
        assert!(beds::exists(&store, &key).await.unwrap(), "{url}: shared");
        let (b, from_b) = obtain(&store, there.path(), &spec, &|_| {}).await.unwrap();
        assert_eq!(from_b, BedSource::Store, "{url}: not settled again");
        assert_eq!(a.discs(), b.discs(), "the same bed");
        let (_, again) = obtain(&store, there.path(), &spec, &|_| {}).await.unwrap();
        assert_eq!(
            again,
            BedSource::File,
            "{url}: then from its own file cache"
        );
    }
);

each_backend!(
    two_workers_wanting_the_same_new_bed_at_once_settle_it_once,
    |url| async move {
        let first = Store::open(url).await.unwrap();
        // on PostgreSQL a second pool, as a second process would have; on in-memory SQLite the
        // two workers of one process
        let second = if url.contains(":memory:") {
            first.clone()
        } else {
            Store::open(url).await.unwrap()
        };
        let (d1, d2) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let spec = lugdem::dem::presets::bed("quick-linear").unwrap();
        let (r1, r2) = tokio::join!(
            obtain(&first, d1.path(), &spec, &|_| {}),
            obtain(&second, d2.path(), &spec, &|_| {})
        );
        let mut sources = [r1.unwrap().1, r2.unwrap().1];
        sources.sort_by_key(|s| format!("{s:?}"));
        assert_eq!(sources, [BedSource::Settled, BedSource::Store], "{url}");
    }
);
