//! Fieldless enums with one stable snake_case spelling per variant, the same
//! string in every output (CSV, MCAP, JSON, the command line).

/// A spelling that names no variant.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}`: expected one of {}", expected.join(", "))]
pub struct UnknownName {
    pub text: String,
    pub expected: &'static [&'static str],
}

/// Declares a fieldless enum whose every variant has one stable snake_case name.
macro_rules! named_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident => $text:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $name {
            $($(#[$vmeta])* $variant,)+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant,)+];

            /// Every spelling, in declaration order (for error messages and flags).
            pub const NAMES: &'static [&'static str] = &[$($text,)+];

            /// The one spelling used in every output.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }

            /// The variant spelled `text`, if any.
            pub fn parse(text: &str) -> Option<$name> {
                $name::ALL.iter().copied().find(|v| v.as_str() == text)
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl ::serde::Serialize for $name {
            fn serialize<S: ::serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.as_str())
            }
        }

        impl<'de> ::serde::Deserialize<'de> for $name {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let text = <String as ::serde::Deserialize>::deserialize(d)?;
                $name::parse(&text).ok_or_else(|| ::serde::de::Error::unknown_variant(&text, $name::NAMES))
            }
        }

        impl ::std::str::FromStr for $name {
            type Err = $crate::model::named::UnknownName;
            fn from_str(text: &str) -> Result<Self, Self::Err> {
                $name::parse(text).ok_or_else(|| $crate::model::named::UnknownName {
                    text: text.to_string(),
                    expected: $name::NAMES,
                })
            }
        }
    };
}

pub(crate) use named_enum;

#[cfg(test)]
mod tests {
    named_enum! {
        /// A test enum.
        Fruit {
            Apple => "apple",
            BloodOrange => "blood_orange",
        }
    }

    #[test]
    fn a_name_reads_back_as_its_variant_and_nothing_else_does() {
        for f in Fruit::ALL {
            assert_eq!(f.as_str().parse::<Fruit>(), Ok(*f));
            assert_eq!(serde_json::from_str::<Fruit>(&serde_json::to_string(f).unwrap()).unwrap(), *f);
        }
        let e = "BloodOrange".parse::<Fruit>().unwrap_err();
        assert_eq!(e.to_string(), "`BloodOrange`: expected one of apple, blood_orange");
        let e = serde_json::from_str::<Fruit>("\"pear\"").unwrap_err().to_string();
        assert!(e.contains("unknown variant `pear`, expected `apple` or `blood_orange`"), "{e}");
    }
}
