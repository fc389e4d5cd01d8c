//! The lifelong loop's unit tests: seeded orders.

use super::plan::seeded_orders;

#[test]
fn seeded_orders_are_permutations_and_reproducible() {
    let a = seeded_orders(3, 2, None, 7).unwrap();
    assert_eq!(a, seeded_orders(3, 2, None, 7).unwrap());
    assert_ne!(a, seeded_orders(3, 2, None, 8).unwrap());
    for o in &a {
        assert_eq!(o.start.len(), 2);
        let mut all: Vec<usize> = o.start.iter().chain(&o.tasks).copied().collect();
        all.sort_unstable();
        assert_eq!(all, (1..=10).collect::<Vec<_>>());
    }
    let fixed = seeded_orders(2, 2, Some(&[3, 7]), 1).unwrap();
    assert!(
        fixed
            .iter()
            .all(|o| o.start == [3, 7] && o.tasks.len() == 8)
    );
    assert!(seeded_orders(1, 2, Some(&[3, 3]), 1).is_err());
    assert!(seeded_orders(1, 2, Some(&[11]), 1).is_err());
}
