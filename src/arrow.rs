//! The parts of Apache Arrow this crate uses, under the paths of the `arrow` umbrella crate.
//!
//! The umbrella crate always builds its compute kernels (cast, ord, arith, string, row: about a
//! fifth of a fresh build's compile time, with chrono's formatting, regex and lexical-core), of
//! which the dataset needs four small operations. Those are here, written for the few types the
//! dataset's columns have ([`compute::cast`], [`compute::sort_to_indices`]); the array, schema and
//! selection crates (which parquet needs anyway) are re-exported as they are.

/// Arrays, builders and record batches (`arrow_array`, with `ArrayData` from `arrow_data`).
pub mod array {
    pub use arrow_array::builder::*;
    pub use arrow_array::*;
    pub use arrow_data::ArrayData;
}

/// Data types, fields and schemas (`arrow_schema`), with the primitive type markers.
pub mod datatypes {
    pub use arrow_array::types::*;
    pub use arrow_schema::*;
}

/// The error of every Arrow operation.
pub mod error {
    pub use arrow_schema::ArrowError;
}

/// Concatenation and selection (`arrow_select`), and the casts and the sort the dataset needs.
pub mod compute {
    use std::sync::Arc;

    use arrow_array::cast::AsArray;
    use arrow_array::types::{
        Float32Type, Float64Type, Int8Type, Int16Type, Int32Type, Int64Type, UInt8Type, UInt16Type,
        UInt32Type, UInt64Type,
    };
    use arrow_array::{
        Array, ArrayRef, DictionaryArray, PrimitiveArray, StringArray, UInt32Array,
        types::ArrowPrimitiveType,
    };
    use arrow_schema::{ArrowError, DataType};

    pub use arrow_select::concat::concat_batches;
    pub use arrow_select::take::{take, take_record_batch};

    /// `a` as type `to`, for the conversions the dataset makes: a type to itself; text between
    /// `Utf8` and `Dictionary(Int32, Utf8)`; any integer to `Int32` or `Int64` (checked: a value
    /// out of range is an error, never a null or a wrapped value); `Float32` to `Float64`.
    /// Anything else is an error naming both types, not a silent conversion.
    pub fn cast(a: &dyn Array, to: &DataType) -> Result<ArrayRef, ArrowError> {
        let from = a.data_type();
        if from == to {
            return Ok(arrow_array::make_array(a.to_data()));
        }
        let dict_of_text = |t: &DataType| matches!(t, DataType::Dictionary(k, v) if **k == DataType::Int32 && **v == DataType::Utf8);
        match (from, to) {
            (DataType::Utf8, t) if dict_of_text(t) => {
                let d: DictionaryArray<Int32Type> = a.as_string::<i32>().iter().collect();
                Ok(Arc::new(d))
            }
            (f, DataType::Utf8) if dict_of_text(f) => {
                let d = a.as_dictionary::<Int32Type>();
                let text = take(d.values().as_ref(), d.keys(), None)?;
                let text: &StringArray = text.as_string::<i32>();
                Ok(Arc::new(text.clone()))
            }
            (DataType::Float32, DataType::Float64) => {
                let f = a.as_primitive::<Float32Type>();
                Ok(Arc::new(f.unary::<_, Float64Type>(f64::from)))
            }
            (f, DataType::Int32) if f.is_integer() => integers::<Int32Type>(a, to),
            (f, DataType::Int64) if f.is_integer() => integers::<Int64Type>(a, to),
            (f, t) => Err(ArrowError::CastError(format!(
                "no conversion from {f} to {t} in this crate (only text to and from \
                 dictionaries, integers to Int32 or Int64, Float32 to Float64)"
            ))),
        }
    }

    /// Integer array `a` as `O`, every value checked against `O`'s range.
    fn integers<O>(a: &dyn Array, to: &DataType) -> Result<ArrayRef, ArrowError>
    where
        O: ArrowPrimitiveType,
        O::Native: TryFrom<i128>,
    {
        fn each<I: ArrowPrimitiveType, O: ArrowPrimitiveType>(
            a: &dyn Array,
            to: &DataType,
        ) -> Result<ArrayRef, ArrowError>
        where
            I::Native: Into<i128>,
            O::Native: TryFrom<i128>,
        {
            let p = a.as_primitive::<I>();
            let out: PrimitiveArray<O> = p.try_unary(|v| {
                let wide: i128 = v.into();
                O::Native::try_from(wide).map_err(|_| {
                    ArrowError::CastError(format!("value {wide} is out of range for {to}"))
                })
            })?;
            Ok(Arc::new(out))
        }
        match a.data_type() {
            DataType::Int8 => each::<Int8Type, O>(a, to),
            DataType::Int16 => each::<Int16Type, O>(a, to),
            DataType::Int32 => each::<Int32Type, O>(a, to),
            DataType::Int64 => each::<Int64Type, O>(a, to),
            DataType::UInt8 => each::<UInt8Type, O>(a, to),
            DataType::UInt16 => each::<UInt16Type, O>(a, to),
            DataType::UInt32 => each::<UInt32Type, O>(a, to),
            DataType::UInt64 => each::<UInt64Type, O>(a, to),
            t => Err(ArrowError::CastError(format!("{t} is not an integer type"))),
        }
    }

    /// The row order that sorts integer column `a` ascending (stable; nulls last).
    pub fn sort_to_indices(a: &dyn Array) -> Result<UInt32Array, ArrowError> {
        fn wide<T: ArrowPrimitiveType>(a: &dyn Array) -> Vec<Option<i128>>
        where
            T::Native: Into<i128>,
        {
            a.as_primitive::<T>()
                .iter()
                .map(|v| v.map(Into::into))
                .collect()
        }
        let keys = match a.data_type() {
            DataType::Int32 => wide::<Int32Type>(a),
            DataType::Int64 => wide::<Int64Type>(a),
            DataType::UInt32 => wide::<UInt32Type>(a),
            DataType::UInt64 => wide::<UInt64Type>(a),
            t => {
                return Err(ArrowError::InvalidArgumentError(format!(
                    "sorting a {t} column (only integer columns are sorted)"
                )));
            }
        };
        let n = u32::try_from(keys.len())
            .map_err(|_| ArrowError::InvalidArgumentError("more than 2^32 rows".into()))?;
        let mut order: Vec<u32> = (0..n).collect();
        // None after every value: (is_none, value) orders Some before None.
        order.sort_by_key(|&i| {
            let k = keys[i as usize];
            (k.is_none(), k)
        });
        Ok(UInt32Array::from(order))
    }

    #[cfg(test)]
    mod tests {
        use super::*;
        use arrow_array::{Float32Array, Int32Array, Int64Array, UInt8Array, UInt64Array};

        #[test]
        fn text_round_trips_through_a_dictionary() {
            let t = StringArray::from(vec![Some("b"), None, Some("a"), Some("b")]);
            let dict = DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8));
            let d = cast(&t, &dict).unwrap();
            assert_eq!(d.data_type(), &dict);
            assert_eq!(d.as_dictionary::<Int32Type>().values().len(), 2);
            let back = cast(d.as_ref(), &DataType::Utf8).unwrap();
            assert_eq!(back.as_string::<i32>(), &t);
        }

        #[test]
        fn integers_are_checked_not_wrapped() {
            let u = UInt64Array::from(vec![Some(3), None, Some(i32::MAX as u64)]);
            let i = cast(&u, &DataType::Int32).unwrap();
            assert_eq!(
                i.as_primitive::<Int32Type>(),
                &Int32Array::from(vec![Some(3), None, Some(i32::MAX)])
            );
            let big = UInt64Array::from(vec![u64::MAX]);
            assert!(
                cast(&big, &DataType::Int64)
                    .unwrap_err()
                    .to_string()
                    .contains("out of range")
            );
            let over = Int64Array::from(vec![i64::from(i32::MIN) - 1]);
            assert!(cast(&over, &DataType::Int32).is_err());
            let small = UInt8Array::from(vec![255]);
            let w = cast(&small, &DataType::Int64).unwrap();
            assert_eq!(w.as_primitive::<Int64Type>().value(0), 255);
        }

        #[test]
        fn floats_widen_and_other_pairs_are_refused() {
            let f = Float32Array::from(vec![Some(0.5), None]);
            let w = cast(&f, &DataType::Float64).unwrap();
            assert_eq!(w.as_primitive::<Float64Type>().value(0), 0.5);
            assert!(w.is_null(1));
            let e = cast(&f, &DataType::Int32).unwrap_err().to_string();
            assert!(e.contains("Float32") && e.contains("Int32"), "{e}");
        }

        #[test]
        fn sort_is_stable_with_nulls_last() {
            let a = Int64Array::from(vec![Some(5), None, Some(-1), Some(5), Some(0)]);
            let o = sort_to_indices(&a).unwrap();
            assert_eq!(o.values().to_vec(), vec![2, 4, 0, 3, 1]);
            assert!(sort_to_indices(&StringArray::from(vec!["x"])).is_err());
        }
    }
}
