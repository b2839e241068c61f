// Errors as values for the code outside algo/ (firmware, hal, host tool): a result that holds
// either a value or an Error with a human-readable message and a code. Messages name the thing
// that failed (file, line, key, device) so they can be shown to the user as they are.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace easecam {

struct Error {
    // What a caller may branch on; the message is for people and may change. Most errors are
    // kFailed: a code is added where a caller must tell one case from the others.
    enum class Code {
        kFailed,    // the operation failed: I/O, corrupt or refused data, ...
        kNotATake,  // the folder named is no take at all (no MANIFEST): bad input, not a failed check
    };
    std::string message;
    Code code = Code::kFailed;
};

template <class T>
class [[nodiscard]] Expected {
public:
    Expected(T value) : v_(std::move(value)) {}          // NOLINT: implicit by design
    Expected(Error error) : v_(std::move(error)) {}      // NOLINT

    bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }
    T& value() & { return std::get<0>(v_); }
    const T& value() const& { return std::get<0>(v_); }
    T&& value() && { return std::get<0>(std::move(v_)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const Error& error() const { return std::get<1>(v_); }

private:
    std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Expected<void> {
public:
    Expected() = default;
    Expected(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT
    bool ok() const { return ok_; }
    explicit operator bool() const { return ok_; }
    const Error& error() const { return error_; }

private:
    Error error_;
    bool ok_ = true;
};

using Status = Expected<void>;

inline Error make_error(std::string message, Error::Code code = Error::Code::kFailed) {
    return Error{std::move(message), code};
}

}  // namespace easecam
