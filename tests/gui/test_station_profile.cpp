// Station profiles from the window: the user saves one with Save profile…,
// the window's runs use it and record it, and the command line uses the same
// profile by name (`ringalign align --profile NAME`); a profile file that
// cannot be read is said in the status and the window goes on without it.
#include <QtTest>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QProcess>
#include <QTimer>

#include <algorithm>

#include "gui_test_support.hpp"
#include "plots.hpp"
#include "profile_dialog.hpp"
#include "session.hpp"
#include "station_profile.hpp"

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

namespace {

// Types a value into a spin box of the dialog as a user would.
template <typename Spin>
void type(QDialog& dialog, const char* name, const QString& text) {
    auto* spin = dialog.findChild<Spin*>(name);
    if (!spin) qFatal("no field %s", name);
    spin->selectAll();
    QTest::keyClicks(spin, text);
}

// Fills in the Save profile dialog once it is open (it is modal), then presses Save.
void fillProfileDialogWhenOpen(const QString& name, bool* filled) {
    QTimer::singleShot(50, [name, filled] {
        auto* dialog = qobject_cast<QDialog*>(QApplication::activeModalWidget());
        if (!dialog || dialog->objectName() != "profileDialog") qFatal("the profile dialog did not open");
        auto* nameEdit = dialog->findChild<QLineEdit*>("profileNameEdit");
        nameEdit->selectAll();
        QTest::keyClicks(nameEdit, name);
        type<QDoubleSpinBox>(*dialog, "laserPowerSpin", "2.000");
        type<QDoubleSpinBox>(*dialog, "dropGainSpin", "47000");
        type<QDoubleSpinBox>(*dialog, "halfWidthSpin", "1.500");
        type<QSpinBox>(*dialog, "pointsSpin", "401");
        type<QDoubleSpinBox>(*dialog, "profileHeaterLimitSpin", "2.00");
        type<QSpinBox>(*dialog, "profileWatchdogSpin", "2000");
        *filled = true;
        QTest::mouseClick(dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Save), Qt::LeftButton);
    });
}

}  // namespace

class StationProfileTest : public QObject {
    Q_OBJECT
private slots:
    void aProfileSavedInTheWindowIsUsedByTheCommandLine() {
        MainWindow window;
        window.show();
        child<QSpinBox>(window, "paceSpin")->setValue(0);
        auto* combo = child<QComboBox>(window, "profileCombo");
        QCOMPARE(combo->count(), 1);  // none saved yet: only "(none)"

        bool filled = false;
        fillProfileDialogWhenOpen("bench window", &filled);
        click(window, "saveProfileButton");
        QVERIFY(filled);
        const QString file = QString::fromStdString(profilesDirectory()) + "/bench window.json";
        QVERIFY2(QFile::exists(file), qPrintable(file));
        QCOMPARE(combo->currentText(), QString("bench window"));  // the saved profile is the one in use
        QCOMPARE(child<QDoubleSpinBox>(window, "voltageLimitSpin")->value(), 2.0);
        QCOMPARE(child<QSpinBox>(window, "watchdogSpin")->value(), 2000);

        // The window's run uses it and records it.
        QVERIFY(pickDie(window, "A"));
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        typeTarget(window, 1550.6);
        click(window, "alignButton");
        QVERIFY(finished.wait(120000));
        const Session windowRun = *window.lastSession();
        QCOMPARE(windowRun.profile.value("name", ""), std::string("bench window"));
        QCOMPARE(windowRun.profile["sweep_points"].get<int>(), 401);
        QCOMPARE(windowRun.spectrumAfter.size(), size_t(401));
        QCOMPARE(windowRun.calibration["drop_transimpedance_ohm"].get<double>(), 47000.0);
        QVERIFY(!window.heaterPlot()->voltages().isEmpty());
        for (double v : window.heaterPlot()->voltages()) QVERIFY(v <= 2.0 + 1e-9);

        // The command line, by name, in the same data directory.
        QTemporaryDir out;
        const QString session = out.filePath("cli.json");
        QProcess cli;
        cli.start(RINGALIGN_BINARY, {"align", "--sim", "--chip", "A", "--target", "1550.6", "--json", "--profile",
                                     "bench window", "--session", session});
        QVERIFY(cli.waitForFinished(120000));
        QVERIFY2(cli.exitCode() == 0 || cli.exitCode() == 1, cli.readAllStandardError().constData());
        const Session cliRun = loadSession(session.toStdString());
        QCOMPARE(QString::fromStdString(cliRun.profile.dump()), QString::fromStdString(windowRun.profile.dump()));
        QCOMPARE(cliRun.calibration, windowRun.calibration);
        QCOMPARE(cliRun.spectrumAfter.size(), size_t(401));
        QVERIFY(std::abs(cliRun.spectrumAfter.wavelengthNm.front() - (1550.6 - 1.5)) < 1e-9);
        const auto result = nlohmann::json::parse(cli.readAllStandardOutput().toStdString());
        for (double v : result["voltages_v"].get<std::vector<double>>()) QVERIFY(v <= 2.0 + 1e-9);
    }

    void theChoiceIsKeptAndABrokenProfileIsSaid() {
        {
            MainWindow window;  // the previous test's choice, kept between launches
            QCOMPARE(child<QComboBox>(window, "profileCombo")->currentText(), QString("bench window"));
        }
        const QString broken = QString::fromStdString(profilesDirectory()) + "/broken.json";
        {
            QFile f(broken);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(R"({"format": "ringalign-profile", "name": "broken", "heater_limit_v": -1})");
        }
        MainWindow window;
        window.show();
        auto* combo = child<QComboBox>(window, "profileCombo");
        QVERIFY(combo->findText("broken") >= 0);
        combo->setCurrentIndex(combo->findText("broken"));
        QVERIFY2(window.statusError().contains("heater_limit_v"), qPrintable(window.statusError()));
        QCOMPARE(combo->currentIndex(), 0);  // back to none
        QFile f(broken);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QVERIFY(f.readAll().contains("-1"));  // the file is as it was
        // A connect without a profile: the session records none.
        child<QSpinBox>(window, "paceSpin")->setValue(0);
        QVERIFY(pickDie(window, "B"));
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        click(window, "alignButton");
        QVERIFY(finished.wait(120000));
        QVERIFY(window.lastSession()->profile.is_null());
    }

    void theDialogRefusesABadNameAndStaysOpen() {
        QTemporaryDir dir;
        StationProfile start;
        start.name = "";
        ProfileDialog dialog(start, dir.path());
        dialog.show();
        dialog.accept();
        QVERIFY(dialog.isVisible());
        QVERIFY(dialog.findChild<QLabel*>("profileProblem")->text().contains("field 'name'"));
        QVERIFY(QDir(dir.path()).entryList(QDir::Files).isEmpty());
        QTest::keyClicks(dialog.findChild<QLineEdit*>("profileNameEdit"), "ok name");
        dialog.accept();
        QVERIFY(QFile::exists(dir.filePath("ok name.json")));
        QCOMPARE(loadProfile("ok name", dir.path().toStdString()).sweepPoints, StationProfile{}.sweepPoints);
    }
};

RINGALIGN_GUI_TEST_MAIN(StationProfileTest)
#include "test_station_profile.moc"
