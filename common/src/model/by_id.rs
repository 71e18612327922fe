//! Finding a vehicle's place in a list kept sorted by id.

/// Where `id` is in `items`, sorted by `id_of`. Fleets are mostly numbered
/// 0, 1, 2, ...: look where the id would be first, then search.
pub fn position_by_id<T>(items: &[T], id: u32, id_of: impl Fn(&T) -> u32) -> Option<usize> {
    match items.get(id as usize) {
        Some(x) if id_of(x) == id => Some(id as usize),
        _ => items.binary_search_by_key(&id, id_of).ok(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_and_sparse_ids_are_found_and_missing_ones_are_not() {
        let dense = [0u32, 1, 2, 3];
        assert_eq!(position_by_id(&dense, 2, |&i| i), Some(2));
        let sparse = [1u32, 4, 1000, 1003];
        assert_eq!(position_by_id(&sparse, 1000, |&i| i), Some(2));
        assert_eq!(position_by_id(&sparse, 1, |&i| i), Some(0));
        assert_eq!(position_by_id(&sparse, 3, |&i| i), None);
        assert_eq!(position_by_id(&sparse, 5000, |&i| i), None);
    }
}
