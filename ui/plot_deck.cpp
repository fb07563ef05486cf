#include "plot_deck.hpp"

#include <QAction>
#include <QComboBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QVBoxLayout>
#include <algorithm>

#include "plots.hpp"

namespace ringalign::ui {

PlotDeck::PlotDeck(QWidget* parent) : QWidget(parent) {
    setObjectName("plotDeck");
    auto* grid = new QGridLayout(this);
    grid->setContentsMargins(4, 4, 4, 4);
    grid->setSpacing(6);
    spectrum_ = new SpectrumPlot;
    map_ = new DetuningMapPlot;
    heaters_ = new HeaterPlot;
    convergence_ = new ConvergencePlot;

    auto* mapPanel = new QWidget;
    auto* mapLayout = new QVBoxLayout(mapPanel);
    mapLayout->setContentsMargins(0, 0, 0, 0);
    auto* pairRow = new QHBoxLayout;
    mapRingX_ = new QComboBox;
    mapRingX_->setObjectName("mapRingX");
    mapRingY_ = new QComboBox;
    mapRingY_->setObjectName("mapRingY");
    pairRow->addWidget(new QLabel("Map rings"));
    pairRow->addWidget(mapRingX_);
    pairRow->addWidget(new QLabel("×"));
    pairRow->addWidget(mapRingY_);
    pairRow->addStretch(1);
    mapLayout->addLayout(pairRow);
    mapLayout->addWidget(map_, 1);
    auto onPair = [this] {
        if (!mapRingsDiffer()) map_->setNote("Choose two different rings");
        redrawTrajectory();
        map_->replot();
        emit mapRingsChanged(mapRingX(), mapRingY());
    };
    connect(mapRingX_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, onPair);
    connect(mapRingY_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, onPair);

    grid->addWidget(spectrum_, 0, 0, 1, 3);
    grid->addWidget(mapPanel, 1, 0);
    grid->addWidget(heaters_, 1, 1);
    grid->addWidget(convergence_, 1, 2);
    grid->setRowStretch(0, 5);
    grid->setRowStretch(1, 5);
    grid->setColumnStretch(0, 4);
    grid->setColumnStretch(1, 3);
    grid->setColumnStretch(2, 4);
    for (const auto& figure : figures()) figure.first->setMinimumSize(260, 220);
}

QVector<std::pair<QwtPlot*, QString>> PlotDeck::figures() const {
    return {{spectrum_, "spectrum"}, {map_, "detuning-map"}, {heaters_, "heaters"}, {convergence_, "convergence"}};
}

void PlotDeck::setRingCount(int rings, bool keepChoice) {
    if (keepChoice && mapRingX_->count() == rings) return;
    const QSignalBlocker bx(mapRingX_), by(mapRingY_);
    mapRingX_->clear();
    mapRingY_->clear();
    for (int i = 0; i < rings; ++i) {
        mapRingX_->addItem(QString("ring %1").arg(i + 1));
        mapRingY_->addItem(QString("ring %1").arg(i + 1));
    }
    mapRingX_->setCurrentIndex(rings > 0 ? 0 : -1);
    mapRingY_->setCurrentIndex(rings > 0 ? std::min(1, rings - 1) : -1);
}

int PlotDeck::mapRingX() const { return mapRingX_->currentIndex(); }
int PlotDeck::mapRingY() const { return mapRingY_->currentIndex(); }
bool PlotDeck::mapRingsDiffer() const { return mapRingX() >= 0 && mapRingY() >= 0 && mapRingX() != mapRingY(); }

void PlotDeck::clearReads() {
    convergence_->clear();
    phaseHistory_.clear();
    map_->setTrajectory({});
}

void PlotDeck::appendReads(const std::vector<ReadRecord>& reads, const std::vector<std::vector<double>>& phasesRad) {
    std::vector<double> drop, phaseError;
    drop.reserve(reads.size());
    for (const ReadRecord& r : reads) drop.push_back(r.reading.drop);
    for (const std::vector<double>& phases : phasesRad) {
        phaseError.push_back(wrappedPhaseNorm(phases));
        phaseHistory_.push_back(phases);
    }
    convergence_->append(drop, phaseError);
    if (!phasesRad.empty()) redrawTrajectory();
}

bool PlotDeck::showMap(const DetuningMap& map, double alignedPower, int ringX, int ringY, const QString& note) {
    if (ringX != mapRingX() || ringY != mapRingY()) return false;
    map_->setMap(map, alignedPower);
    map_->setNote(note);
    return true;
}

int PlotDeck::trajectoryLength() const { return static_cast<int>(phaseHistory_.size()); }

void PlotDeck::redrawTrajectory() {
    const int x = mapRingX(), y = mapRingY();
    QVector<QPointF> points;
    if (x >= 0 && y >= 0) {
        points.reserve(static_cast<int>(phaseHistory_.size()));
        for (const auto& phases : phaseHistory_)
            if (static_cast<int>(phases.size()) > std::max(x, y)) points.push_back({phases[x], phases[y]});
    }
    map_->setTrajectory(points);
}

void PlotDeck::replotAll() {
    for (const auto& figure : figures()) figure.first->replot();
}

void PlotDeck::repaintAll() {
    for (const auto& figure : figures()) {
        figure.first->replot();
        figure.first->repaint();
    }
}

void PlotDeck::addPlotMenus(QMenu* menu) {
    for (const auto& figure : figures()) menu->addMenu(figure.first->title().text())->addActions(figure.first->canvas()->actions());
}

void PlotDeck::addResetAction(QMenu* menu) {
    QAction* reset = menu->addAction("&Reset all views", this, [this] {
        for (const auto& figure : figures()) plotNavigator(figure.first)->reset();
    });
    reset->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
}

PlotNavigator* plotNavigator(QwtPlot* plot) {
    return plot->findChild<PlotNavigator*>(QString(), Qt::FindDirectChildrenOnly);
}

}  // namespace ringalign::ui
