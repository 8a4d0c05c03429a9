//! Random byte edits of a map file are either rejected or decode to the identical map: the
//! checksum and the header's meaning checks leave no edit that changes what is flown.

use absrp_propmap::{generate, MapConfig, PropMap};
use absrp_thermo::ThermoDb;
use proptest::prelude::*;
use std::sync::OnceLock;

fn original() -> &'static Vec<u8> {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let cfg = MapConfig::from_toml(
            "[grid]\nn_p_comb = 6\nn_p_exp = 6\nn_mdot = 6\n[propellant]\nof = [4.0]\n\
             models = [\"mean\"]\n[output]\ndir = \"x\"\nplots = false\n",
        )
        .unwrap();
        let maps = generate(&ThermoDb::embedded(), &cfg, &|_, _| {}).unwrap();
        maps[0].to_bytes().unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn byte_edits_are_rejected_or_harmless(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in prop::option::of(any::<prop::sample::Index>()),
    ) {
        let orig = original();
        let mut b = orig.clone();
        for (at, v) in &edits {
            let i = at.index(b.len());
            b[i] = *v;
        }
        if let Some(c) = cut {
            b.truncate(c.index(b.len()));
        }
        match PropMap::from_bytes(&b, "edited.map") {
            Err(e) => {
                let m = e.to_string();
                prop_assert!(!m.is_empty() && !m.contains('\n'), "{m}");
            }
            Ok(map) => {
                // accepted: then it is the same map, byte for byte
                prop_assert_eq!(&map.to_bytes().unwrap(), orig);
            }
        }
    }
}
