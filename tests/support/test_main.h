// One test executable per tests/<stage> folder (tests/CMakeLists.txt): each <unit>_test.cpp keeps
// its code in a namespace named after the file and registers its QtTest class under the file's
// name with one of the macros below, QtTest's QTEST_*MAIN with a registration instead of a
// main(). tests/support/test_main.cpp's main() runs the one its first argument names:
//   build/tests/robot_tests kinematics_test [QtTest's options and function names]
// and CTest has one entry per test file that does just that. Compiling a folder's files together
// (unity batches) shares the template instantiations and the precompiled header's load between
// them; the per-file namespaces keep their helpers apart.
#pragma once

#include <QtTest/QtTest>

#include <type_traits>

#if defined(QT_WIDGETS_LIB)
#include <QtWidgets/QApplication>
#elif defined(QT_GUI_LIB)
#include <QtGui/QGuiApplication>
#endif

namespace gw::test {

using TestMain = int (*)(int argc, char** argv);

// Adds `main` to the executable's tests under the stem of `file` (its __FILE__).
struct Registration {
  Registration(const char* file, TestMain main);
};

// A test class's static initMain(), called before the application object exists (QtTest's hook).
template <typename T, typename = void>
struct HasInitMain : std::false_type {};
template <typename T>
struct HasInitMain<T, std::void_t<decltype(T::initMain())>> : std::true_type {};
template <typename T>
void callInitMain() {
  if constexpr (HasInitMain<T>::value) T::initMain();
}

}  // namespace gw::test

// The application object QTEST_MAIN makes: QApplication where the file sees QtWidgets,
// QGuiApplication where it sees QtGui alone, else QCoreApplication.
#if defined(QT_WIDGETS_LIB)
#define GW_TEST_APPLICATION QApplication
#elif defined(QT_GUI_LIB)
#define GW_TEST_APPLICATION QGuiApplication
#else
#define GW_TEST_APPLICATION QCoreApplication
#endif

#define GW_TEST_APP_SETUP(App)   \
  App app(argc, argv);           \
  app.setAttribute(Qt::AA_Use96Dpi, true);

#define GW_TEST_MAIN_WRAPPER(TestObject, setup)                                 \
  int gwTestMain(int argc, char* argv[]) {                                      \
    ::gw::test::callInitMain<TestObject>();                                     \
    setup                                                                       \
    TestObject tc;                                                              \
    QTEST_SET_MAIN_SOURCE_PATH                                                  \
    return QTest::qExec(&tc, argc, argv);                                       \
  }                                                                             \
  const ::gw::test::Registration gwTestRegistration(__FILE__, gwTestMain);

// QTEST_MAIN, QTEST_GUILESS_MAIN and QTEST_APPLESS_MAIN, registered.
#define GW_TEST_MAIN(TestObject) GW_TEST_MAIN_WRAPPER(TestObject, GW_TEST_APP_SETUP(GW_TEST_APPLICATION))
#define GW_TEST_GUILESS_MAIN(TestObject) \
  GW_TEST_MAIN_WRAPPER(TestObject, GW_TEST_APP_SETUP(QCoreApplication))
#define GW_TEST_NO_APPLICATION
#define GW_TEST_APPLESS_MAIN(TestObject) GW_TEST_MAIN_WRAPPER(TestObject, GW_TEST_NO_APPLICATION)
// A file with a main of its own (environment set-up, a child-process mode): registers `function`,
// an `int (int argc, char** argv)` that does what the file's main would.
#define GW_TEST_CUSTOM_MAIN(function) \
  const ::gw::test::Registration gwTestRegistration(__FILE__, function);
