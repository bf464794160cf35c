//! Each enum's `as_str` is the name serde puts on the wire, for every variant.

use pawlink_protocol::{ErrorCode, EventKind, Mode, Motion};

fn wire<T: serde::Serialize>(value: T) -> String {
    serde_json::to_value(value).unwrap().as_str().unwrap().to_owned()
}

#[test]
fn as_str_is_the_wire_name_of_every_variant() {
    for kind in EventKind::ALL {
        assert_eq!(kind.as_str(), wire(kind));
    }
    for code in ErrorCode::ALL {
        assert_eq!(code.as_str(), wire(code));
    }
    for motion in Motion::ALL {
        assert_eq!(motion.as_str(), wire(motion));
    }
    for mode in Mode::ALL {
        assert_eq!(mode.as_str(), wire(mode));
    }
}
